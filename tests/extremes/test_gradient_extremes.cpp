// SPDX-License-Identifier: GPL-3.0-or-later
// The combination's gradient where the cross-bilateral weights misbehave numerically:
// huge colour differences that underflow the weights, windows where every neighbour's weight
// is ~0 and only the centre weight tau remains, and the smallest bandwidth the activation
// allows (b -> 1 / 1e-4). In each, the oracle's analytic gradient (double) must match central
// finite differences, and the SIMD kernel's float loss and gradient must be finite and match
// the oracle. Settings B and D, the ones with weights.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "combination.hpp"
#include "combination_oracle.hpp"
#include "random_frame.hpp"

namespace sspc::testing {
namespace {

const Features kAll{true, true, true, false};
constexpr int kW = 12, kH = 9, kWindow = 7;

// Raw parameters for one pixel: slopes and tau uniform in +-1.5, every bandwidth's raw value
// `band_raw` (+ jitter): b = 1 / (softplus(raw)^2 + 1e-4), so raw -8 gives b ~ 1e4.
std::vector<double> pixel_params(const ParamLayout& l, std::mt19937& rng, double band_raw,
                                 double tau_raw) {
    std::uniform_real_distribution<double> u(-1.5, 1.5), jitter(-0.25, 0.25);
    std::vector<double> p(size_t(l.count));
    for (double& v : p) v = u(rng);
    for (int c : {l.band_albedo, l.band_normal, l.band_visibility, l.band_noisy, l.band_denoised})
        if (c >= 0) p[size_t(c)] = band_raw + jitter(rng);
    if (!std::isnan(tau_raw)) p[size_t(l.centre)] = tau_raw;
    return p;
}

// The neighbour weights (centre excluded) the oracle computes at (cx, cy), to show that a
// scenario is what it says.
struct WeightCensus {
    double smallest = INFINITY, largest = 0, sum = 0, tau = 0;
    double largest_bandwidth = 0;
    int below_float = 0, count = 0;  // weights under FLT_MIN, of all neighbours
};

WeightCensus weight_census(const OracleFrame<double>& f, const ParamLayout& l, int cx, int cy,
                           const std::vector<double>& raw) {
    const OracleParams<double> p(l, raw.data());
    WeightCensus c;
    c.tau = p.tau;
    c.largest_bandwidth = std::max({p.band_a, p.band_n, p.band_v, p.band_y, p.band_z});
    const int r = kWindow / 2;
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
            if (dx == 0 && dy == 0) continue;
            const auto t = distances(f, l, cx, cy, cx + dx, cy + dy);
            const double w = std::exp(-(p.band_a * t[0] + p.band_n * t[1] + p.band_v * t[2] +
                                        p.band_y * t[3] + p.band_z * t[4]));
            c.smallest = std::min(c.smallest, w), c.largest = std::max(c.largest, w);
            c.sum += w, c.below_float += w < FLT_MIN, ++c.count;
        }
    return c;
}

// Census over the interior pixel the finite-difference check uses, with its parameters.
WeightCensus census_at_interior(const RandomFrame& fa, Setting setting, double band_raw,
                                double tau_raw) {
    const ParamLayout l = ParamLayout::make(setting, kAll);
    std::mt19937 rng(7);
    const auto raw = pixel_params(l, rng, band_raw, tau_raw);
    const WeightCensus c = weight_census(fa.oracle<double>(), l, 5, 4, raw);
    std::printf(
        "weights: smallest %.3g largest %.3g sum %.3g tau %.3g, %d of %d below FLT_MIN; "
        "largest bandwidth %.4g\n",
        c.smallest, c.largest, c.sum, c.tau, c.below_float, c.count, c.largest_bandwidth);
    return c;
}

// Central differences of the oracle's loss in double against its analytic gradient, at an
// interior pixel, a corner and a pixel outside the image (training patches have those).
void expect_gradient_matches_finite_differences(const RandomFrame& fa, const RandomFrame& fb,
                                                Setting setting, double band_raw, double tau_raw,
                                                double step) {
    const auto a = fa.oracle<double>(), b = fb.oracle<double>();
    const ParamLayout l = ParamLayout::make(setting, kAll);
    std::mt19937 rng(7);
    for (auto [cx, cy] : {std::pair{5, 4}, std::pair{0, kH - 1}, std::pair{-2, 10}}) {
        const std::vector<double> raw = pixel_params(l, rng, band_raw, tau_raw);
        const auto analytic = oracle_loss_gradient(a, b, l, kWindow, cx, cy, raw.data());
        for (int c = 0; c < l.count; ++c) {
            auto plus = raw, minus = raw;
            plus[size_t(c)] += step, minus[size_t(c)] -= step;
            const double numeric = (oracle_loss(a, b, l, kWindow, cx, cy, plus.data()) -
                                    oracle_loss(a, b, l, kWindow, cx, cy, minus.data())) /
                                   (2 * step);
            const double g = analytic[size_t(c)];
            ASSERT_TRUE(std::isfinite(g)) << "channel " << c;
            EXPECT_NEAR(g, numeric, 1e-7 + 1e-5 * std::max(std::abs(numeric), std::abs(g)))
                << "parameter channel " << c << " at (" << cx << ", " << cy << ")";
        }
    }
}

// The SIMD training kernel (float) on the whole image plus a margin outside it, against the
// oracle in double: loss within 1e-4 relative, each gradient channel within 2e-3 of its
// largest magnitude (the tolerance of test_combination.cpp) plus the float rounding of the
// pixel's own terms, every value finite. That rounding matters where the exact gradient
// vanishes (g = y_c when only tau remains): float's g differs from y_c by ~window^2 ulps,
// and dL/dtau = G (y_c - g) / W turns that into |G| (|y_c| + |g|) window^2 eps / W.
void expect_kernel_matches_oracle(const RandomFrame& fa, const RandomFrame& fb, Setting setting,
                                  double band_raw, double tau_raw) {
    const Region region{-2, -1, kW + 3, kH + 2};
    const Region domain = domain_for(kW, kH, region, kWindow);
    const HalfFrame a = fa.half(domain), b = fb.half(domain);
    const ParamLayout l = ParamLayout::make(setting, kAll);
    const size_t plane = size_t(region.width) * region.height;
    std::mt19937 rng(11);
    std::vector<float> raw(size_t(l.count) * plane);
    for (size_t i = 0; i < plane; ++i) {
        const auto p = pixel_params(l, rng, band_raw, tau_raw);
        for (int c = 0; c < l.count; ++c) raw[size_t(c) * plane + i] = float(p[size_t(c)]);
    }
    std::vector<float> grad(raw.size());
    const float scale = 0.25f;
    const double loss = combine_train(grad.data(), a, b, l, kWindow, region, raw.data(), scale);

    const auto oa = fa.oracle<double>(), ob = fb.oracle<double>();
    double expected_loss = 0;
    std::vector<double> expected(raw.size()), rounding(plane);
    for (int j = 0; j < region.height; ++j)
        for (int i = 0; i < region.width; ++i) {
            const size_t at = size_t(j) * region.width + i;
            std::vector<double> p(size_t(l.count));
            for (int c = 0; c < l.count; ++c) p[size_t(c)] = raw[size_t(c) * plane + at];
            const int cx = region.x + i, cy = region.y + j;
            expected_loss += oracle_loss(oa, ob, l, kWindow, cx, cy, p.data());
            double weight_sum = 0, largest_G = 0, largest_value = 0;
            const auto gc = oracle_g(oa, l, kWindow, cx, cy, p.data(), &weight_sum);
            const double zm = (ob.at(kDenoisedR, cx, cy) + ob.at(kDenoisedG, cx, cy) +
                               ob.at(kDenoisedB, cx, cy)) /
                              3;
            for (int k = 0; k < 3; ++k) {
                const double t = ob.at(Plane(kNoisyR + k), cx, cy);
                largest_G =
                    std::max(largest_G, std::abs(2 * (gc[size_t(k)] - t) / (zm * zm + 1e-2)));
                largest_value =
                    std::max(largest_value,
                             std::abs(oa.at(Plane(kNoisyR + k), cx, cy)) + std::abs(gc[size_t(k)]));
            }
            rounding[at] = scale * largest_G * largest_value / std::max(weight_sum, 1e-5) *
                           kWindow * kWindow * FLT_EPSILON;
            const auto g = oracle_loss_gradient(oa, ob, l, kWindow, cx, cy, p.data());
            for (int c = 0; c < l.count; ++c)
                expected[size_t(c) * plane + at] = scale * g[size_t(c)];
        }
    ASSERT_TRUE(std::isfinite(loss));
    EXPECT_NEAR(loss, expected_loss, 1e-4 * expected_loss);
    for (int c = 0; c < l.count; ++c) {
        double largest = 0;
        for (size_t i = 0; i < plane; ++i)
            largest = std::max(largest, std::abs(expected[size_t(c) * plane + i]));
        for (size_t i = 0; i < plane; ++i) {
            const float g = grad[size_t(c) * plane + i];
            ASSERT_TRUE(std::isfinite(g)) << "channel " << c << " pixel " << i;
            ASSERT_NEAR(g, expected[size_t(c) * plane + i], 1e-9 + 2e-3 * largest + rounding[i])
                << "parameter channel " << c << " pixel " << i;
        }
    }
}

// The right half's colours scaled by 1e6 (fireflies everywhere, squared distances ~1e12)
// and its albedo by 100: with bandwidths around 1, weights between the halves and inside
// the right one are exp(-50) to exp(-1e5), mostly below float's smallest normal (exp(-87))
// and often below double's (exp(-745)); in the left half they are ordinary.
RandomFrame huge_differences(unsigned seed) {
    RandomFrame f(kW, kH, kAll, seed);
    for (size_t i = 0; i < size_t(kW) * kH; ++i) {
        if (int(i % kW) < kW / 2) continue;
        for (int c = 0; c < 3; ++c) {
            f.noisy[3 * i + c] *= 1e6f, f.denoised[3 * i + c] *= 1e6f;
            f.albedo[3 * i + c] *= 100.0f;
        }
    }
    return f;
}

// Every buffer within 1e-2 of a constant: distance terms ~1e-4, so that even the largest
// bandwidth (1e4) leaves weights of order 0.01 to 1 to differentiate through.
RandomFrame nearly_flat(unsigned seed) {
    RandomFrame f(kW, kH, kAll, seed);
    auto flatten = [](std::vector<float>& v, float centre) {
        for (float& x : v) x = centre + 1e-2f * (x - std::floor(x));
    };
    flatten(f.noisy, 0.5f), flatten(f.denoised, 0.5f), flatten(f.albedo, 0.3f);
    flatten(f.normal, 0.2f), flatten(f.visibility, 0.8f);
    return f;
}

class GradientExtreme : public ::testing::TestWithParam<Setting> {};

TEST_P(GradientExtreme, UnderflowingWeightsOnHugeDifferences) {
    const RandomFrame a = huge_differences(1), b = huge_differences(2);
    const WeightCensus c = census_at_interior(a, GetParam(), 0.0, NAN);
    EXPECT_GE(c.below_float, c.count / 4);  // many weights underflow float ...
    EXPECT_GT(c.largest, 1e-2);             // ... beside ordinary ones
    // Relative steps: the loss is ~1e12 here.
    expect_gradient_matches_finite_differences(a, b, GetParam(), 0.0, NAN, 1e-6);
    expect_kernel_matches_oracle(a, b, GetParam(), 0.0, NAN);
}

TEST_P(GradientExtreme, OnlyTheCentreWeightRemains) {
    // Bandwidths ~1e4 on ordinary content: every neighbour's exponent is >= ~1e2, so the
    // window reduces to tau and g = y_c. The gradient must be the (tiny) exact one, not NaN
    // from 0 * Inf or 0 / 0.
    const RandomFrame a(kW, kH, kAll, 3), b(kW, kH, kAll, 4);
    const WeightCensus c = census_at_interior(a, GetParam(), -8.0, NAN);
    EXPECT_LT(c.largest, 1e-30);
    expect_gradient_matches_finite_differences(a, b, GetParam(), -8.0, NAN, 1e-6);
    expect_kernel_matches_oracle(a, b, GetParam(), -8.0, NAN);

    // And g really is the centre's colour: no neighbour leaks in.
    const Region region{0, 0, kW, kH};
    const HalfFrame half = a.half(domain_for(kW, kH, region, kWindow));
    const ParamLayout l = ParamLayout::make(GetParam(), kAll);
    std::vector<float> raw = random_params(l.count, region, 5);
    const size_t plane = size_t(kW) * kH;
    for (int c : {l.band_albedo, l.band_normal, l.band_visibility, l.band_noisy, l.band_denoised})
        std::fill_n(raw.begin() + std::ptrdiff_t(size_t(c) * plane), plane, -8.0f);
    std::vector<float> out(3 * plane);
    combine(out.data(), half, l, kWindow, region, raw.data());
    for (int k = 0; k < 3; ++k)
        for (size_t i = 0; i < plane; ++i)
            ASSERT_NEAR(out[k * plane + i], a.noisy[3 * i + size_t(k)],
                        1e-5f * a.noisy[3 * i + size_t(k)])
                << "pixel " << i << " channel " << k;
}

TEST_P(GradientExtreme, TauAtItsFloorWithNeighboursNearlyGone) {
    // tau at its floor (raw -12: softplus 6e-6, tau ~1.1e-4) and bandwidths ~20 that leave
    // neighbour weights summing to the same order: g is the most sensitive to tau and to the
    // bandwidths here (dg/dtau ~ sum(w) (y_c - u) / W^2).
    const RandomFrame a(kW, kH, kAll, 5), b(kW, kH, kAll, 6);
    const WeightCensus c = census_at_interior(a, GetParam(), -1.4, -12.0);
    EXPECT_LT(c.tau, 1.1e-4);
    EXPECT_GT(c.sum, 0.1 * c.tau);
    EXPECT_LT(c.sum, 100 * c.tau);
    expect_gradient_matches_finite_differences(a, b, GetParam(), -1.4, -12.0, 1e-7);
    expect_kernel_matches_oracle(a, b, GetParam(), -1.4, -12.0);
}

TEST_P(GradientExtreme, SmallestBandwidth) {
    // raw -8: b = 1 / (softplus^2 + 1e-4) ~ 0.999e4, within 0.1 % of the activation's limit
    // 1e4, on content flat enough that the weights stay between 0.01 and 1.
    const RandomFrame a = nearly_flat(7), b = nearly_flat(8);
    const WeightCensus c = census_at_interior(a, GetParam(), -8.0, NAN);
    EXPECT_GT(c.largest_bandwidth, 0.99e4);
    EXPECT_GT(c.smallest, 1e-2);
    expect_gradient_matches_finite_differences(a, b, GetParam(), -8.0, NAN, 1e-5);
    expect_kernel_matches_oracle(a, b, GetParam(), -8.0, NAN);
}

INSTANTIATE_TEST_SUITE_P(WeightedSettings, GradientExtreme,
                         ::testing::Values(Setting::B, Setting::D),
                         [](const ::testing::TestParamInfo<Setting>& info) {
                             return std::string("Setting") + setting_name(info.param);
                         });

}  // namespace
}  // namespace sspc::testing
