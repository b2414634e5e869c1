// SPDX-License-Identifier: GPL-3.0-or-later
// correct() on frames full of the extremes renders have: black, constant and partly black frames,
// fireflies, huge feature values, denormals, negative colours, NaN and ±Inf in every buffer
// alone and together, degenerate normals and albedo, identical halves (learning rate 0) and
// denoisers that did nothing or destroyed everything. Every case runs on every combination
// setting (A-D) with the `fast` and `paper` presets; expect_sane_correction() lists what each
// run must give, and cases with an obvious answer check it too.
//
// Fireflies of 1e8 and more with training are in test_firefly_learning_rate.cpp: they need a
// change to the learning rate in correct.cpp first (see there).
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "extreme_checks.hpp"

namespace sspc::testing {
namespace {

constexpr int kWidth = kExtremeWidth, kHeight = kExtremeHeight;

// One extreme: how to make the frame, the report's non-finite counts, and any expectation
// beyond expect_sane_correction()'s.
struct Extreme {
    std::string name;
    std::function<void(ExtremeFrame&)> plant;
    NonFiniteList non_finite;
    std::function<void(const ExtremeFrame&, const Options&, const Outcome&)> check;
    bool untrained = false;  // epochs 0 and no warm-up step
};

// Every output sample equals `colour` within `relative` (RGB interleaved).
void expect_output_is(const Outcome& r, const float (&colour)[3], float relative) {
    for (size_t i = 0; i < r.out.size(); ++i)
        ASSERT_NEAR(r.out[i], colour[i % 3], relative * colour[i % 3])
            << "pixel " << i / 3 << " channel " << i % 3;
}

void copy_half_a_to_b(ExtremeFrame& f) {
    for (int i = 0; i < int(Buffer::Count); i += 2) f[Buffer(i + 1)] = f[Buffer(i)];
}

std::vector<Extreme> make_extremes() {
    std::vector<Extreme> list;

    list.push_back({"AllZero",
                    [](ExtremeFrame& f) {
                        for (int i = 0; i < int(Buffer::Count); ++i) f.fill(Buffer(i), 0.0f);
                    },
                    {},
                    [](const ExtremeFrame&, const Options&, const Outcome& r) {
                        EXPECT_EQ(r.report.learning_rate, 0.0);
                        const float black[3] = {0, 0, 0};
                        expect_output_is(r, black, 0.0f);  // g is a weighted mean of zeros
                    }});

    // Every buffer constant, both halves alike: g of a constant is that constant whatever
    // the network predicts (all differences vanish, the weights cancel in the mean).
    list.push_back({"Constant",
                    [](ExtremeFrame& f) {
                        for (Buffer b : {Buffer::NoisyA, Buffer::DenoisedA})
                            for (size_t i = 0; i < f[b].size(); ++i)
                                f[b][i] = 0.25f * float(1 << (i % 3));  // 0.25, 0.5, 1
                        for (size_t i = 0; i < f[Buffer::NormalA].size(); ++i)
                            f[Buffer::NormalA][i] = i % 3 == 2 ? 1.0f : 0.0f;
                        f.fill(Buffer::AlbedoA, 0.5f);
                        f.fill(Buffer::VisibilityA, 1.0f);
                        f.fill(Buffer::DepthA, 3.0f);
                        copy_half_a_to_b(f);
                    },
                    {},
                    [](const ExtremeFrame&, const Options&, const Outcome& r) {
                        const float colour[3] = {0.25f, 0.5f, 1.0f};
                        expect_output_is(r, colour, 1e-5f);
                    }});

    // A black background without geometry beside the content: colours, albedo, normals,
    // visibility and depth all exactly 0 on the left half.
    list.push_back({"BlackBackground",
                    [](ExtremeFrame& f) {
                        for (int i = 0; i < int(Buffer::Count); ++i) {
                            const Buffer b = Buffer(i);
                            for (int y = 0; y < kHeight; ++y)
                                for (int x = 0; x < kWidth / 2; ++x)
                                    for (int c = 0; c < buffer_channels(b); ++c)
                                        f.at(b, x, y, c) = 0.0f;
                        }
                    },
                    {},
                    {}});

    // A pure emitter: a bright region (1e4, noise-free as emitters are, denoised alike) beside
    // the noisy content: colour distances of ~1e8 in every window that crosses its edge.
    list.push_back(
        {"PureEmitter",
         [](ExtremeFrame& f) {
             for (Buffer b : {Buffer::NoisyA, Buffer::NoisyB, Buffer::DenoisedA, Buffer::DenoisedB})
                 for (int y = 0; y < kHeight; ++y)
                     for (int x = 0; x < kWidth / 2; ++x)
                         for (int c = 0; c < 3; ++c) f.at(b, x, y, c) = 1e4f;
         },
         {},
         {}});

    list.push_back({"Fireflies1e4", [](ExtremeFrame& f) { plant_fireflies(f, 1e4f); }, {}, {}});

    // Fireflies of 1e4, 1e8 and FLT_MAX/4 through the trained network's path without a
    // training step (epochs 0, no warm-up), so that the learning rate plays no part: the
    // forward network and the combination must stay finite for any finite input.
    list.push_back({"FireflySetUntrained", plant_firefly_set, {}, {}, true});

    // Huge finite values in the feature buffers (a broken AOV).
    list.push_back({"HugeFeatures",
                    [](ExtremeFrame& f) {
                        const float big = FLT_MAX / 4;
                        for (Buffer b : {Buffer::AlbedoA, Buffer::NormalB})
                            for (int c = 0; c < 3; ++c) f.at(b, 7, 7, c) = big;
                        f.at(Buffer::NormalA, 14, 10, 2) = -big;
                        f.at(Buffer::AlbedoB, 2, 11, 1) = 1e8f;
                        f.at(Buffer::VisibilityA, 9, 3) = big;
                        f.at(Buffer::VisibilityB, 13, 10) = -big;
                        f.at(Buffer::DepthA, 4, 4) = big;
                        f.at(Buffer::DepthB, 15, 11) = 1e8f;
                    },
                    {},
                    {}});

    // Values near FLT_MIN and denormals in every buffer (features also negative). g is a
    // weighted mean of u_i = y_i - slopes * differences, |u_i| <= |y| + 2 (|z| + |a| + |n|)
    // <= 7 max, so the output stays below 7 max.
    list.push_back(
        {"NearFltMinAndDenormals",
         [](ExtremeFrame& f) {
             const float values[] = {
                 FLT_MIN, 4 * FLT_MIN, FLT_MIN / 2, 1e-40f, 1e-45f /* the smallest denormal */,
                 0.0f};
             for (int i = 0; i < int(Buffer::Count); ++i) {
                 std::vector<float>& v = f[Buffer(i)];
                 const float sign = is_colour(Buffer(i)) ? 1.0f : -1.0f;
                 for (size_t k = 0; k < v.size(); ++k)
                     v[k] = values[(k * 7 + size_t(i)) % 6] * (k % 2 ? sign : 1.0f);
             }
         },
         {},
         [](const ExtremeFrame&, const Options&, const Outcome& r) {
             for (float v : r.out) ASSERT_LE(v, 7 * 4 * FLT_MIN);
         }});

    // Small negative colours (Cycles' filtering) are clamped to 0; negative features are kept.
    list.push_back({"NegativeValues",
                    [](ExtremeFrame& f) {
                        for (Buffer b : {Buffer::NoisyA, Buffer::NoisyB})
                            for (size_t k = 0; k < f[b].size(); k += 7)
                                f[b][k] = -1e-3f * float(k % 5 + 1);
                        for (Buffer b : {Buffer::DenoisedA, Buffer::DenoisedB})
                            for (size_t k = 3; k < f[b].size(); k += 11) f[b][k] = -1e-4f;
                        for (size_t k = 0; k < f[Buffer::AlbedoA].size(); k += 13)
                            f[Buffer::AlbedoA][k] = -0.01f;
                    },
                    {},
                    {}});

    // Background without geometry: zero-length normals on the left third; elsewhere
    // normals of length 3 and 0.1 (unnormalised AOVs).
    list.push_back(
        {"ZeroLengthAndNonUnitNormals",
         [](ExtremeFrame& f) {
             for (Buffer b : {Buffer::NormalA, Buffer::NormalB})
                 for (int y = 0; y < kHeight; ++y)
                     for (int x = 0; x < kWidth; ++x)
                         for (int c = 0; c < 3; ++c)
                             f.at(b, x, y, c) *= x < kWidth / 3 ? 0.0f : (x + y) % 2 ? 3.0f : 0.1f;
         },
         {},
         {}});

    list.push_back({"AlbedoZeroAndAboveOne",
                    [](ExtremeFrame& f) {
                        for (Buffer b : {Buffer::AlbedoA, Buffer::AlbedoB})
                            for (int y = 0; y < kHeight; ++y)
                                for (int x = 0; x < kWidth; ++x)
                                    for (int c = 0; c < 3; ++c)
                                        f.at(b, x, y, c) =
                                            y < kHeight / 2 ? 0.0f : 1.5f + float((x + c) % 4);
                    },
                    {},
                    {}});

    // yA = yB: the estimated variance, and with it the learning rate, is 0. Training must
    // then leave the network as initialised: the output equals the untrained network's.
    list.push_back({"IdenticalHalves",
                    copy_half_a_to_b,
                    {},
                    [](const ExtremeFrame& f, const Options& o, const Outcome& r) {
                        EXPECT_EQ(r.report.learning_rate, 0.0);
                        Options untrained = o;
                        untrained.epochs = 0;
                        untrained.warmup_step = false;
                        const Outcome u = run_correct(f, untrained);
                        ASSERT_TRUE(u.status) << u.status.message;
                        EXPECT_TRUE(u.out == r.out) << "training with learning rate 0 changed it";
                    }});

    list.push_back({"DenoiserDidNothing",
                    [](ExtremeFrame& f) {
                        f[Buffer::DenoisedA] = f[Buffer::NoisyA];
                        f[Buffer::DenoisedB] = f[Buffer::NoisyB];
                    },
                    {},
                    {}});

    list.push_back({"DenoiserDestroyedEverything",
                    [](ExtremeFrame& f) {
                        f.fill(Buffer::DenoisedA, 0.5f);
                        f.fill(Buffer::DenoisedB, 0.5f);
                    },
                    {},
                    {}});

    // NaN and ±Inf in each buffer alone ...
    for (int i = 0; i < int(Buffer::Count); ++i) {
        const Buffer b = Buffer(i);
        list.push_back({std::string("NonFiniteIn_") + buffer_name(b),
                        [b](ExtremeFrame& f) { plant_non_finite(f, b); },
                        {{buffer_name(b), 3, 3}},
                        {}});
    }
    // ... and in all of them at once, with fireflies.
    list.push_back({"NonFiniteEverywhereWithFireflies1e4",
                    [](ExtremeFrame& f) {
                        plant_fireflies(f, 1e4f);
                        plant_non_finite_everywhere(f);
                    },
                    non_finite_everywhere_counts(),
                    {}});
    return list;
}

const std::vector<Extreme>& extremes() {
    static const std::vector<Extreme> list = make_extremes();
    return list;
}

// (index into extremes(), setting, preset)
using Case = std::tuple<int, Setting, std::string>;

class ValueExtreme : public ::testing::TestWithParam<Case> {};

TEST_P(ValueExtreme, FiniteOutputFiniteLossAndNonFiniteInputsNamed) {
    const auto& [index, setting, preset_name] = GetParam();
    const Extreme& e = extremes()[size_t(index)];
    ExtremeFrame f(kWidth, kHeight);
    e.plant(f);
    Options o = preset_on_small_frame(preset_name, setting);
    if (e.untrained) o.epochs = 0, o.warmup_step = false;
    const Outcome r = expect_sane_correction(f, o, e.non_finite);
    if (e.check && r.status) e.check(f, o, r);
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
    const auto& [index, setting, preset_name] = info.param;
    return extremes()[size_t(index)].name + "_Setting" + setting_name(setting) + "_" + preset_name;
}

INSTANTIATE_TEST_SUITE_P(
    EverySettingFastAndPaper, ValueExtreme,
    ::testing::Combine(::testing::Range(0, int(extremes().size())),
                       ::testing::Values(Setting::A, Setting::B, Setting::C, Setting::D),
                       ::testing::Values(std::string("fast"), std::string("paper"))),
    case_name);

// The worst frame above with the presets exactly as shipped (their 128² patch mirrored over
// the small frame), in the paper's setting D; one thread as above.
TEST(ValueExtremeShippedPresets, NonFiniteEverywhereWithFirefliesStaysFinite) {
    ExtremeFrame f(kWidth, kHeight);
    plant_fireflies(f, 1e4f);
    plant_non_finite_everywhere(f);
    for (const char* name : {"fast", "paper"}) {
        SCOPED_TRACE(name);
        Options o = *preset(name);
        o.threads = 1;
        o.use_depth = true;  // every buffer, depth included
        expect_sane_correction(f, o, non_finite_everywhere_counts());
    }
}

}  // namespace
}  // namespace sspc::testing
