// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/metrics.hpp"

#include <cmath>
#include <limits>

namespace sspc {

namespace {

// Mean over pixels and RGB of f(x, ref, mean_rgb(ref)), accumulated in double row by row.
template <class F>
double mean_rgb(const ImageView& x, const ImageView& ref, F f) {
    if (x.width != ref.width || x.height != ref.height || x.width <= 0 || x.height <= 0 ||
        x.channels < 3 || ref.channels < 3 || !x.present() || !ref.present())
        return std::numeric_limits<double>::quiet_NaN();
    double sum = 0.0;
    for (int y = 0; y < x.height; ++y) {
        double row = 0.0;
        for (int i = 0; i < x.width; ++i) {
            const double r0 = ref.at(i, y, 0), r1 = ref.at(i, y, 1), r2 = ref.at(i, y, 2);
            const double m = (r0 + r1 + r2) / 3.0;
            row += f(x.at(i, y, 0), r0, m) + f(x.at(i, y, 1), r1, m) + f(x.at(i, y, 2), r2, m);
        }
        sum += row;
    }
    return sum / (3.0 * x.width * x.height);
}

}  // namespace

double relmse(const ImageView& x, const ImageView& ref) {
    return mean_rgb(
        x, ref, [](double v, double r, double m) { return (v - r) * (v - r) / (m * m + 1e-2); });
}

double mse(const ImageView& x, const ImageView& ref) {
    return mean_rgb(x, ref, [](double v, double r, double) { return (v - r) * (v - r); });
}

double psnr(const ImageView& x, const ImageView& ref) {
    const double e = mse(x, ref);
    return e > 0.0 ? -10.0 * std::log10(e) : std::numeric_limits<double>::infinity();
}

double smape(const ImageView& x, const ImageView& ref) {
    return mean_rgb(x, ref, [](double v, double r, double) {
        return std::abs(v - r) / (std::abs(v) + std::abs(r) + 1e-2);
    });
}

}  // namespace sspc
