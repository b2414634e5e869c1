// SPDX-License-Identifier: GPL-3.0-or-later
// Float32 against float64 accumulation: the engine's SIMD combination (float32) on the example
// frame against the scalar oracle instantiated on double, with the same per-pixel parameters,
// in the paper's setting D with its 19x19 window. Prints and records the largest relative
// difference and checks it against the bound derived below; the oracle instantiated on float
// (plain scalar float arithmetic) is measured beside it for comparison.
#include <gtest/gtest.h>

#include <OpenImageIO/imagebuf.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "combination.hpp"
#include "combination_oracle.hpp"
#include "half_frame.hpp"
#include "parameter_network.hpp"
#include "random_frame.hpp"
#include "sspc/oiio/image_buffers.hpp"

namespace sspc::testing {
namespace {

constexpr int kWindow = 19;

// One pass of the example frame as interleaved float.
struct Pass {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;
    ImageView view() const {
        return ImageView::interleaved(pixels.data(), width, height, channels);
    }
};

Pass load(const std::string& file, const std::string& pass, int channels) {
    OIIO::ImageBuf buf = oiio::load_pass(file, pass);
    EXPECT_FALSE(buf.has_error()) << buf.geterror();
    OIIO::ROI roi = buf.roi();
    roi.chbegin = 0, roi.chend = channels;
    Pass p{roi.width(), roi.height(), channels, {}};
    p.pixels.resize(size_t(p.width) * p.height * channels);
    buf.get_pixels(roi, OIIO::TypeFloat, p.pixels.data());
    return p;
}

// Half A of the example frame, loaded once: the engine's HalfFrame and the same (repaired,
// clamped) samples as oracle frames in double and float.
struct ExampleHalf {
    HalfFrame half;
    OracleFrame<double> exact;
    OracleFrame<float> single;
    int width = 0, height = 0;
};

const ExampleHalf& example_half() {
    static const ExampleHalf h = [] {
        const std::string file = std::string(SSPC_EXAMPLE_DATA) + "/example_A.exr";
        const Pass y = load(file, "ViewLayer.Combined", 3);
        const Pass z = load(file, "Composite.Combined", 3);
        const Pass albedo = load(file, "ViewLayer.Denoising Albedo", 3);
        const Pass normal = load(file, "ViewLayer.Denoising Normal", 3);
        const Pass ao = load(file, "ViewLayer.AO", 1);
        ExampleHalf e;
        e.width = y.width, e.height = y.height;
        const Region image{0, 0, e.width, e.height};
        e.half = HalfFrame({y.view(), z.view(), albedo.view(), normal.view(), ao.view()},
                           domain_for(e.width, e.height, image, kWindow));
        auto fill = [&](auto& frame) {
            frame.width = e.width, frame.height = e.height, frame.features = e.half.features();
            for (int p = 0; p < kPlaneCount; ++p) {
                if (!e.half.has(Plane(p))) continue;
                auto& plane = frame.planes[size_t(p)];
                plane.resize(size_t(e.width) * e.height);
                for (int j = 0; j < e.height; ++j)
                    for (int i = 0; i < e.width; ++i)
                        plane[size_t(j) * e.width + i] = e.half.at(Plane(p), i, j)[0];
            }
        };
        fill(e.exact);
        fill(e.single);
        return e;
    }();
    return h;
}

// The raw parameters the engine's network (seed 0, untrained) predicts for half A: its input
// planes in correct()'s order, concat[y, albedo, visibility, normal, z].
std::vector<float> network_params(const ExampleHalf& e, const ParamLayout& l) {
    const Plane order[] = {kNoisyR,    kNoisyG,     kNoisyB,   kAlbedoR, kAlbedoG,
                           kAlbedoB,   kVisibility, kNormalX,  kNormalY, kNormalZ,
                           kDenoisedR, kDenoisedG,  kDenoisedB};
    ParameterNetwork network(13, l.count, 8, 16, 0);
    const size_t plane = size_t(e.width) * e.height;
    std::vector<float> input(size_t(network.padded_inputs()) * plane, 0.0f);
    for (size_t c = 0; c < 13; ++c)
        for (int j = 0; j < e.height; ++j)
            std::copy_n(e.half.at(order[c], 0, j), e.width,
                        input.begin() + std::ptrdiff_t(c * plane + size_t(j) * e.width));
    const float* out = network.forward(input.data(), 1, e.height, e.width, false);
    return std::vector<float>(out, out + size_t(l.count) * plane);
}

struct Difference {
    double max_relative = 0;     // over samples with |g64| >= the floor
    double max_absolute = 0;     // over the others
    double max_conditioned = 0;  // |g32 - g64| / (sum_i w_i |u_i| / sum_i w_i), all samples
    double cond_at_max = 0;      // sum w |u| / |sum w u| where max_relative was found
};

// sum_i w_i |u_ik| / sum_i w_i for channel k at (cx, cy): the scale float rounding of the
// sums works on (it equals |g| when every u_ik has one sign).
std::array<double, 3> absolute_scale(const OracleFrame<double>& f, const ParamLayout& l, int cx,
                                     int cy, const double* raw) {
    const OracleParams<double> p(l, raw);
    const int r = kWindow / 2;
    double W = 0;
    std::array<double, 3> s{};
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
            const int ix = cx + dx, iy = cy + dy;
            double w = p.tau;
            if (dx != 0 || dy != 0) {
                const auto t = distances(f, l, cx, cy, ix, iy);
                w = std::exp(-(p.band_a * t[0] + p.band_n * t[1] + p.band_v * t[2] +
                               p.band_y * t[3] + p.band_z * t[4]));
            }
            W += w;
            for (int k = 0; k < 3; ++k) {
                auto d = [&](Plane p0) {
                    return f.at(Plane(p0 + k), ix, iy) - f.at(Plane(p0 + k), cx, cy);
                };
                const double u = f.at(Plane(kNoisyR + k), ix, iy) - p.slope_z[k] * d(kDenoisedR) -
                                 p.slope_a[k] * d(kAlbedoR) - p.slope_n[k] * d(kNormalX);
                s[size_t(k)] += w * std::abs(u);
            }
        }
    for (double& v : s) v /= std::max(W, 1e-5);
    return s;
}

// The float32 result `g32` (3 planes) against the oracle on double, and the oracle on float
// against the same, with the parameters `raw` (layout.count planes).
void measure(const ExampleHalf& e, const ParamLayout& l, const std::vector<float>& raw,
             Difference& simd, Difference& scalar_float, double floor) {
    const size_t plane = size_t(e.width) * e.height;
    std::vector<float> g32(3 * plane);
    combine(g32.data(), e.half, l, kWindow, {0, 0, e.width, e.height}, raw.data());
    for (int y = 0; y < e.height; ++y)
        for (int x = 0; x < e.width; ++x) {
            const size_t i = size_t(y) * e.width + x;
            std::vector<double> pd(size_t(l.count));
            std::vector<float> pf(size_t(l.count));
            for (int c = 0; c < l.count; ++c)
                pf[size_t(c)] = raw[size_t(c) * plane + i], pd[size_t(c)] = pf[size_t(c)];
            const auto g64 = oracle_g(e.exact, l, kWindow, x, y, pd.data());
            const auto gf = oracle_g(e.single, l, kWindow, x, y, pf.data());
            const auto scale = absolute_scale(e.exact, l, x, y, pd.data());
            for (int k = 0; k < 3; ++k) {
                const double exact = g64[size_t(k)];
                auto record = [&](Difference& d, double value) {
                    const double diff = std::abs(value - exact);
                    if (std::abs(exact) >= floor) {
                        if (diff / std::abs(exact) > d.max_relative)
                            d.cond_at_max = scale[size_t(k)] / std::abs(exact);
                        d.max_relative = std::max(d.max_relative, diff / std::abs(exact));
                    } else {
                        d.max_absolute = std::max(d.max_absolute, diff);
                    }
                    if (scale[size_t(k)] > 0)
                        d.max_conditioned = std::max(d.max_conditioned, diff / scale[size_t(k)]);
                };
                record(simd, g32[size_t(k) * plane + i]);
                record(scalar_float, gf[size_t(k)]);
            }
        }
}

// The bound. g = sum_i w_i u_i / sum_i w_i over 361 neighbours. In float each sum carries a
// rounding error up to 361 eps (eps = 2^-24 = 6e-8) of its terms' absolute sum, and each
// weight exp(-e) inherits the absolute error of its exponent, ~eps |e| with |e| < 88 for
// any weight that is not 0: together |g32 - g64| <= (2 * 361 + 88) eps * S = 4.8e-5 S, with
// S = sum w |u| / sum w. Relative to |g| that is 4.8e-5 times the condition factor
// S / |g|, which is 1 where all u_i have one sign (no slopes, or small ones, as the untrained
// network predicts) and large where slopes make u_i cancel (random raw slopes of +-3 reach
// 300 on this frame). So: the difference relative to S is held to the bound everywhere, and
// the plain relative difference to the same bound for the network's parameters; samples
// with |g| below 1e-3 of the frame's mean are held to 1e-4 of the mean absolutely instead.
constexpr double kBound = (2 * 361 + 88) * 0x1p-24;

TEST(FloatPrecision, EngineFloat32AgainstOracleFloat64OnTheExampleFrame) {
    const ExampleHalf& e = example_half();
    ASSERT_EQ(e.width, 128);
    const ParamLayout l = ParamLayout::make(Setting::D, e.half.features());
    ASSERT_EQ(l.count, 15);
    double mean = 0;
    for (int p = kNoisyR; p <= kNoisyB; ++p)
        for (double v : e.exact.planes[size_t(p)]) mean += v;
    mean /= 3.0 * e.width * e.height;
    const double floor = 1e-3 * mean;

    // The untrained network's parameters, and random ones over the range a trained network
    // reaches (raw +-3: bandwidths 0.1 to 430, tau 0.05 to 3, slopes up to tanh 3).
    const Region image{0, 0, e.width, e.height};
    const std::vector<float> sets[] = {network_params(e, l),
                                       random_params(l.count, image, 17, 3.0f)};
    const char* names[] = {"network", "random"};
    double worst = 0;
    for (int s = 0; s < 2; ++s) {
        Difference simd, scalar_float;
        measure(e, l, sets[s], simd, scalar_float, floor);
        std::printf(
            "%s parameters: SIMD float32 vs float64 max relative difference %.3g (absolute %.3g "
            "below |g| %.3g; cond there %.3g; relative to sum w|u|/W %.3g); scalar float32 vs "
            "float64 %.3g (absolute %.3g; relative to sum w|u|/W %.3g)\n",
            names[s], simd.max_relative, simd.max_absolute, floor, simd.cond_at_max,
            simd.max_conditioned, scalar_float.max_relative, scalar_float.max_absolute,
            scalar_float.max_conditioned);
        RecordProperty(std::string(names[s]) + "_max_relative_difference",
                       std::to_string(simd.max_relative));
        RecordProperty(std::string(names[s]) + "_max_difference_relative_to_sum_w_abs_u",
                       std::to_string(simd.max_conditioned));
        EXPECT_LT(simd.max_conditioned, kBound) << names[s];
        EXPECT_LT(simd.max_absolute, 1e-4 * mean) << names[s];
        if (s == 0) EXPECT_LT(simd.max_relative, kBound) << names[s];
        worst = std::max(worst, simd.max_relative);
    }
    RecordProperty("max_relative_difference", std::to_string(worst));
    RecordProperty("bound", std::to_string(kBound));
    std::printf("bound %.3g\n", kBound);
}

}  // namespace
}  // namespace sspc::testing
