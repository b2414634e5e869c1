// SPDX-License-Identifier: GPL-3.0-or-later
// The combination function: the oracle's analytic gradient against finite differences, and
// the SIMD kernel against the oracle, for every setting and feature subset.
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "combination.hpp"
#include "combination_oracle.hpp"
#include "random_frame.hpp"

namespace sspc::testing {
namespace {

// Runs the SIMD forward kernel on a random w×h frame and compares every output with the
// double-precision oracle.
void expect_forward_matches_oracle(Setting setting, Features features, int w, int h, int window,
                                   unsigned seed) {
    const RandomFrame f(w, h, features, seed);
    const Region region{0, 0, w, h};
    const HalfFrame half = f.half(domain_for(w, h, region, window));
    const ParamLayout l = ParamLayout::make(setting, features);
    const auto raw = random_params(l.count, region, seed + 1);
    std::vector<float> out(3 * size_t(w) * h);
    combine(out.data(), half, l, window, region, raw.data());

    const auto oracle = f.oracle<double>();
    const size_t plane = size_t(w) * h;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::vector<double> p(size_t(l.count));
            for (int c = 0; c < l.count; ++c) p[size_t(c)] = raw[c * plane + size_t(y) * w + x];
            const auto g = oracle_g(oracle, l, window, x, y, p.data());
            for (int k = 0; k < 3; ++k)
                ASSERT_NEAR(out[k * plane + size_t(y) * w + x], g[size_t(k)],
                            2e-5 + 2e-4 * std::abs(g[size_t(k)]))
                    << w << "x" << h << " pixel (" << x << ", " << y << ") channel " << k;
        }
}

// Runs the SIMD training kernel on a region reaching past the image's top-left corner and
// compares the loss and every parameter gradient with the oracle.
void expect_training_matches_oracle(Setting setting, Features features, unsigned seed) {
    const int w = 23, h = 17, window = 5;
    const RandomFrame fa(w, h, features, seed), fb(w, h, features, seed + 1);
    const Region region{-5, -3, 29, 13};
    const Region domain = domain_for(w, h, region, window);
    const HalfFrame a = fa.half(domain), b = fb.half(domain);
    const ParamLayout l = ParamLayout::make(setting, features);
    const auto raw = random_params(l.count, region, seed + 2);
    std::vector<float> grad(raw.size());
    const float scale = 0.25f;
    const double loss = combine_train(grad.data(), a, b, l, window, region, raw.data(), scale);

    const auto oa = fa.oracle<double>(), ob = fb.oracle<double>();
    const size_t plane = size_t(region.width) * region.height;
    double expected_loss = 0;
    std::vector<double> expected(raw.size());
    for (int j = 0; j < region.height; ++j)
        for (int i = 0; i < region.width; ++i) {
            std::vector<double> p(size_t(l.count));
            for (int c = 0; c < l.count; ++c)
                p[size_t(c)] = raw[c * plane + size_t(j) * region.width + i];
            const int cx = region.x + i, cy = region.y + j;
            expected_loss += oracle_loss(oa, ob, l, window, cx, cy, p.data());
            const auto g = oracle_loss_gradient(oa, ob, l, window, cx, cy, p.data());
            for (int c = 0; c < l.count; ++c)
                expected[c * plane + size_t(j) * region.width + i] = scale * g[size_t(c)];
        }
    EXPECT_NEAR(loss, expected_loss, 1e-4 * expected_loss);
    for (int c = 0; c < l.count; ++c) {
        double largest = 0;
        for (size_t i = 0; i < plane; ++i)
            largest = std::max(largest, std::abs(expected[c * plane + i]));
        for (size_t i = 0; i < plane; ++i)
            ASSERT_NEAR(grad[c * plane + i], expected[c * plane + i], 1e-9 + 2e-3 * largest)
                << "parameter channel " << c << " pixel " << i;
    }
}

// (setting, albedo, normal, visibility)
using Case = std::tuple<Setting, bool, bool, bool>;

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
    const auto [s, a, n, v] = info.param;
    std::string name = std::string("Setting") + setting_name(s);
    name += a ? "_albedo" : "";
    name += n ? "_normal" : "";
    name += v ? "_visibility" : "";
    return name;
}

class CombinationCase : public ::testing::TestWithParam<Case> {
  protected:
    Setting setting() const { return std::get<0>(GetParam()); }
    Features features() const {
        Features f;
        f.albedo = std::get<1>(GetParam());
        f.normal = std::get<2>(GetParam());
        f.visibility = std::get<3>(GetParam());
        return f;
    }
    ParamLayout layout() const { return ParamLayout::make(setting(), features()); }
};

TEST(ParamLayout, PaperSettingHasTheFifteenChannelsOfMethodMd) {
    const Features all{true, true, true, false};
    const ParamLayout l = ParamLayout::make(Setting::D, all);
    EXPECT_EQ(l.count, 15);
    EXPECT_EQ(l.slope_denoised, 0);
    EXPECT_EQ(l.slope_albedo, 3);
    EXPECT_EQ(l.slope_normal, 6);
    EXPECT_EQ(l.band_albedo, 9);
    EXPECT_EQ(l.band_normal, 10);
    EXPECT_EQ(l.band_visibility, 11);
    EXPECT_EQ(l.band_noisy, 12);
    EXPECT_EQ(l.band_denoised, 13);
    EXPECT_EQ(l.centre, 14);
}

TEST(ParamLayout, MissingFeaturesRemoveTheirParameters) {
    EXPECT_EQ(ParamLayout::make(Setting::D, Features{}).count, 3 + 2 + 1);
    EXPECT_EQ(ParamLayout::make(Setting::A, Features{true, true, true, false}).count, 1);
    EXPECT_EQ(ParamLayout::make(Setting::B, Features{true, false, true, false}).count, 4 + 1);
    EXPECT_EQ(ParamLayout::make(Setting::C, Features{false, true, false, false}).count, 6 + 1);
}

TEST_P(CombinationCase, OracleGradientMatchesFiniteDifferencesInDouble) {
    const RandomFrame fa(9, 8, features(), 11), fb(9, 8, features(), 12);
    const auto a = fa.oracle<double>(), b = fb.oracle<double>();
    const ParamLayout l = layout();
    const int window = 5;
    // An interior pixel, a corner, and one outside the image (training patches have those).
    for (auto [cx, cy] : {std::pair{4, 3}, std::pair{0, 7}, std::pair{-2, 9}}) {
        const auto raw_f = random_params(l.count, {0, 0, 1, 1}, unsigned(100 + cx * 7 + cy));
        std::vector<double> raw(raw_f.begin(), raw_f.end());
        const auto analytic = oracle_loss_gradient(a, b, l, window, cx, cy, raw.data());
        for (int c = 0; c < l.count; ++c) {
            const double h = 1e-6;
            auto plus = raw, minus = raw;
            plus[size_t(c)] += h, minus[size_t(c)] -= h;
            const double numeric = (oracle_loss(a, b, l, window, cx, cy, plus.data()) -
                                    oracle_loss(a, b, l, window, cx, cy, minus.data())) /
                                   (2 * h);
            EXPECT_NEAR(analytic[size_t(c)], numeric,
                        1e-7 + 1e-5 * std::max(std::abs(numeric), std::abs(analytic[size_t(c)])))
                << "parameter channel " << c << " at (" << cx << ", " << cy << ")";
        }
    }
}

TEST_P(CombinationCase, SimdForwardMatchesOracle) {
    // Odd sizes: partial SIMD vectors on every row.
    expect_forward_matches_oracle(setting(), features(), 37, 21, 7, 21);
}

TEST_P(CombinationCase, SimdTrainingLossAndGradientMatchOracle) {
    expect_training_matches_oracle(setting(), features(), 31);
}

INSTANTIATE_TEST_SUITE_P(
    AllSettingsAndFeatureSubsets, CombinationCase,
    ::testing::Combine(::testing::Values(Setting::A, Setting::B, Setting::C, Setting::D),
                       ::testing::Bool(), ::testing::Bool(), ::testing::Bool()),
    case_name);

// Images smaller than the 19x19 window read every neighbour through the mirror rule, many
// of them several periods away.
TEST(CombinationBorders, ImagesSmallerThanTheWindowMatchTheOracle) {
    for (auto [w, h] : {std::pair{1, 1}, std::pair{2, 3}, std::pair{7, 19}})
        expect_forward_matches_oracle(Setting::D, {true, true, true, false}, w, h, 19,
                                      unsigned(40 + w));
}

// A window wider than the frame was extended for would read other memory: an error instead.
TEST(CombinationBorders, AWindowWiderThanTheExtendedDomainIsRejected) {
    const Features features{true, true, true, false};
    const RandomFrame f(16, 12, features, 53);
    const Region region{0, 0, 16, 12};
    const HalfFrame half = f.half(domain_for(16, 12, region, 13));
    const ParamLayout l = ParamLayout::make(Setting::D, features);
    const auto raw = random_params(l.count, region, 54);
    std::vector<float> out(3 * 16 * 12), grad(raw.size());
    EXPECT_NO_THROW(combine(out.data(), half, l, 13, region, raw.data()));
    EXPECT_THROW(combine(out.data(), half, l, 19, region, raw.data()), std::invalid_argument);
    EXPECT_THROW(combine_train(grad.data(), half, half, l, 19, region, raw.data(), 1.0f),
                 std::invalid_argument);
}

// The training pass on spans writes at their pixels exactly what the whole region's pass
// writes there (each pixel's work is its own), its per-pixel losses add up to the loss, and
// nothing outside the spans is touched.
TEST(CombinationSpans, ASpanGivesTheBitsOfTheWholeRegionAndTouchesNothingElse) {
    const Features features{true, true, true, false};
    const int w = 21, h = 9, window = 7;
    const RandomFrame fa(w, h, features, 61), fb(w, h, features, 62);
    const Region region{-2, -1, 24, 11};
    const Region domain = domain_for(w, h, region, window);
    const HalfFrame a = fa.half(domain), b = fb.half(domain);
    const ParamLayout l = ParamLayout::make(Setting::D, features);
    const auto raw = random_params(l.count, region, 63);
    std::vector<float> whole(raw.size());
    combine_train(whole.data(), a, b, l, window, region, raw.data(), 0.5f);

    // Runs of 1, 3 and 13 pixels (lane tails and a vector and more) on three rows.
    const std::vector<RowSpan> spans = {{-2, -1, 13}, {5, 3, 1}, {19, 3, 3}, {0, 9, 11}};
    const float untouched = -7.0f;
    std::vector<float> part(raw.size(), untouched);
    std::vector<float> pixel_loss(size_t(region.width) * region.height, untouched);
    const double loss = combine_train(part.data(), pixel_loss.data(), a, b, l, window, region,
                                      spans, raw.data(), 0.5f);
    const size_t plane = pixel_loss.size();
    double summed = 0;
    for (int y = region.y; y < region.y + region.height; ++y)
        for (int x = region.x; x < region.x + region.width; ++x) {
            bool in_span = false;
            for (const RowSpan& s : spans) in_span |= y == s.y && x >= s.x && x < s.x + s.count;
            const size_t at = size_t(y - region.y) * region.width + size_t(x - region.x);
            if (in_span)
                summed += pixel_loss[at];
            else
                EXPECT_EQ(pixel_loss[at], untouched) << x << ", " << y;
            for (int c = 0; c < l.count; ++c)
                ASSERT_EQ(part[c * plane + at], in_span ? whole[c * plane + at] : untouched)
                    << "pixel (" << x << ", " << y << ") channel " << c;
        }
    EXPECT_NEAR(loss, summed, 1e-12 * std::abs(summed));
    EXPECT_GT(loss, 0.0);
    const std::vector<RowSpan> outside = {{-2, 10, 1}};  // below the region
    EXPECT_THROW(
        combine_train(part.data(), nullptr, a, b, l, window, region, outside, raw.data(), 0.5f),
        std::invalid_argument);
}

// Every SIMD target compiled into this binary that the CPU runs (AVX-512, AVX2, SSE4,
// the portable fallback; NEON on Arm) against the oracle, not only the one dispatch picks.
TEST(CombinationTargets, EveryCompiledTargetMatchesTheOracle) {
    const std::vector<int64_t> targets = hwy::SupportedAndGeneratedTargets();
    ASSERT_FALSE(targets.empty());
    for (int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        EXPECT_EQ(combination_simd_target(), hwy::TargetName(target));
        SCOPED_TRACE(hwy::TargetName(target));
        expect_forward_matches_oracle(Setting::D, {true, true, true, false}, 19, 6, 7, 50);
        expect_training_matches_oracle(Setting::D, {true, true, true, false}, 51);
        expect_training_matches_oracle(Setting::B, {false, true, false, false}, 52);
    }
    hwy::SetSupportedTargetsForTest(0);  // back to the real CPU
    std::printf("checked %zu SIMD targets\n", targets.size());
}

TEST(MirrorIndex, FollowsTheSymmetricRuleOfMethodMd) {
    EXPECT_EQ(mirror_index(-1, 5), 0);
    EXPECT_EQ(mirror_index(-2, 5), 1);
    EXPECT_EQ(mirror_index(5, 5), 4);
    EXPECT_EQ(mirror_index(6, 5), 3);
    EXPECT_EQ(mirror_index(10, 5), 0);   // one full period
    EXPECT_EQ(mirror_index(-11, 5), 0);  // -11 + 10 = -1 -> 0
    EXPECT_EQ(mirror_index(7, 1), 0);
}

}  // namespace
}  // namespace sspc::testing
