// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/metrics.hpp"

#include <cmath>
#include <initializer_list>
#include <limits>

namespace sspc {

namespace {

// Whether the images can be compared: one non-empty size, at least R, G, B each.
bool comparable(std::initializer_list<const ImageView*> images) {
    const ImageView& first = **images.begin();
    for (const ImageView* v : images)
        if (v->width != first.width || v->height != first.height || v->width <= 0 ||
            v->height <= 0 || v->channels < 3 || !v->present())
            return false;
    return true;
}

// Mean over pixels and RGB of f(x, r, mean_rgb(r)), where x(i, y, c) and r(i, y, c) give the
// values compared; accumulated in double row by row.
template <class X, class R, class F>
double mean_rgb(int width, int height, X x, R r, F f) {
    double sum = 0.0;
    for (int y = 0; y < height; ++y) {
        double row = 0.0;
        for (int i = 0; i < width; ++i) {
            const double r0 = r(i, y, 0), r1 = r(i, y, 1), r2 = r(i, y, 2);
            const double m = (r0 + r1 + r2) / 3.0;
            row += f(x(i, y, 0), r0, m) + f(x(i, y, 1), r1, m) + f(x(i, y, 2), r2, m);
        }
        sum += row;
    }
    return sum / (3.0 * width * height);
}

// mean_rgb() of the images `x` and `ref` themselves; NaN when they cannot be compared.
template <class F>
double mean_rgb(const ImageView& x, const ImageView& ref, F f) {
    if (!comparable({&x, &ref})) return std::numeric_limits<double>::quiet_NaN();
    auto at = [](const ImageView& v) {
        return [&v](int i, int y, int c) { return double(v.at(i, y, c)); };
    };
    return mean_rgb(x.width, x.height, at(x), at(ref), f);
}

// relMSE's term of one sample.
double relative_square(double v, double r, double m) { return (v - r) * (v - r) / (m * m + 1e-2); }

}  // namespace

double relmse(const ImageView& x, const ImageView& ref) {
    return mean_rgb(x, ref, relative_square);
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

double temporal_relmse(const ImageView& x, const ImageView& x_prev, const ImageView& ref,
                       const ImageView& ref_prev) {
    if (!comparable({&x, &x_prev, &ref, &ref_prev}))
        return std::numeric_limits<double>::quiet_NaN();
    auto change = [](const ImageView& now, const ImageView& before) {
        return [&now, &before](int i, int y, int c) {
            return double(now.at(i, y, c)) - double(before.at(i, y, c));
        };
    };
    return mean_rgb(x.width, x.height, change(x, x_prev), change(ref, ref_prev), relative_square);
}

}  // namespace sspc
