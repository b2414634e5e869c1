// SPDX-License-Identifier: GPL-3.0-or-later
// Fireflies must not set the learning rate.
//
// The learning rate is 0.01 sqrt(mean((yA - yB)^2 / 4)) (METHOD.md). One firefly of 1e8 in
// each half of a 16x12 frame would make it ~1e4 instead of ~5e-3: the first Adam step would
// move every weight by about that much, the next forward pass overflow and the network be NaN
// from then on. correct.cpp therefore winsorises each sample's half-difference |yA - yB| / 2
// at 100 before squaring, so that a firefly counts like a bright but ordinary noisy sample;
// real frames (../shared/data: at most 81) keep the official learning rate exactly.
#include <gtest/gtest.h>

#include <cfloat>
#include <string>
#include <tuple>

#include "extreme_checks.hpp"

namespace sspc::testing {
namespace {

// (firefly magnitude, setting, preset); magnitude 0 = the set of 1e4, 1e8 and FLT_MAX/4.
using Case = std::tuple<float, Setting, std::string>;

class FireflyTraining : public ::testing::TestWithParam<Case> {};

TEST_P(FireflyTraining, TrainingStaysFinite) {
    const auto& [magnitude, setting, preset_name] = GetParam();
    ExtremeFrame f(kExtremeWidth, kExtremeHeight);
    if (magnitude > 0)
        plant_fireflies(f, magnitude);
    else
        plant_firefly_set(f);
    const Outcome r = expect_sane_correction(f, preset_on_small_frame(preset_name, setting), {});
    // A firefly must not set the step size: at most that of a frame whose every sample
    // differs by 2 x 100 between the halves, 0.01 * 100.
    EXPECT_LE(r.report.learning_rate, 1.0);
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
    const auto& [magnitude, setting, preset_name] = info.param;
    const std::string m = magnitude == 1e8f ? "1e8" : magnitude > 0 ? "FltMaxOver4" : "Set";
    return "Fireflies" + m + "_Setting" + setting_name(setting) + "_" + preset_name;
}

INSTANTIATE_TEST_SUITE_P(
    EverySettingFastAndPaper, FireflyTraining,
    ::testing::Combine(::testing::Values(1e8f, FLT_MAX / 4, 0.0f),
                       ::testing::Values(Setting::A, Setting::B, Setting::C, Setting::D),
                       ::testing::Values(std::string("fast"), std::string("paper"))),
    case_name);

// The worst frame of all: every firefly magnitude and NaN/Inf in every buffer, with the
// presets as shipped.
TEST(FireflyTrainingShippedPresets, NonFiniteEverywhereWithFireflySetStaysFinite) {
    ExtremeFrame f(kExtremeWidth, kExtremeHeight);
    plant_firefly_set(f);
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
