// SPDX-License-Identifier: GPL-3.0-or-later
// The temporal history (Options::temporal_history): the previous frame's output moved along the
// motion pass (temporal_history.hpp) and blended tile by tile where the estimate says so.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "quick_options.hpp"
#include "random_frame.hpp"
#include "sequence_correction.hpp"
#include "sspc/sspc.hpp"
#include "temporal_history.hpp"

namespace sspc::testing {
namespace {

// A state whose history is `w` x `h` with R = 10 x + y, G = 2 R, B = 3 R and depth 2.
ModelState state_with_history(int w, int h) {
    ModelState s;
    s.history_width = w, s.history_height = h;
    s.history.resize(4 * size_t(w) * h);
    const size_t plane = size_t(w) * h;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            for (int c = 0; c < 3; ++c) s.history[c * plane + i] = float(c + 1) * (10.0f * x + y);
            s.history[3 * plane + i] = 2.0f;
        }
    return s;
}

TEST(MovedHistory, FetchesEachPixelWhereTheMotionPassSaysItWas) {
    const int w = 8, h = 6;
    const ModelState s = state_with_history(w, h);
    // Blender's Vector pass: X = +1 (it was one pixel to the right), Y = -1 (one pixel lower,
    // Y counting upwards, i.e. the next row down).
    std::vector<float> motion(2 * size_t(w) * h);
    for (size_t i = 0; i < motion.size(); i += 2) motion[i] = 1.0f, motion[i + 1] = -1.0f;
    std::vector<float> depth(size_t(w) * h, 2.0f);
    depth[size_t(2) * w + 3] = 3.0f;  // another surface than the one seen there before
    const MovedHistory m = move_history(s, ImageView::interleaved(motion.data(), w, h, 2), depth);
    const size_t plane = size_t(w) * h;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            const bool inside = x + 1 < w && y + 1 < h, same_surface = !(x == 3 && y == 2);
            EXPECT_EQ(m.valid[i] != 0, inside && same_surface) << x << "," << y;
            if (m.valid[i])
                for (int c = 0; c < 3; ++c)
                    EXPECT_FLOAT_EQ(m.image[c * plane + i],
                                    float(c + 1) * (10.0f * (x + 1) + y + 1));
        }
}

TEST(MovedHistory, HalfAPixelOfMotionInterpolatesAndNonFiniteMotionIsNeverUsed) {
    const int w = 8, h = 6;
    const ModelState s = state_with_history(w, h);
    std::vector<float> motion(2 * size_t(w) * h, 0.0f);
    for (size_t i = 0; i < motion.size(); i += 2) motion[i] = 0.5f;
    motion[0] = std::numeric_limits<float>::quiet_NaN();
    motion[2] = std::numeric_limits<float>::infinity();
    const std::vector<float> depth(size_t(w) * h, 2.0f);
    const MovedHistory m = move_history(s, ImageView::interleaved(motion.data(), w, h, 2), depth);
    EXPECT_EQ(m.valid[0], 0);
    EXPECT_EQ(m.valid[1], 0);
    const size_t i = size_t(3) * w + 4;
    ASSERT_EQ(m.valid[i], 1);
    EXPECT_FLOAT_EQ(m.image[i], 10.0f * 4.5f + 3.0f);
}

// A static scene (the same content every frame, the noise of each frame's seeds), depth 1 and
// no motion: what the history should average.
struct StaticFrame {
    RandomFrame a, b;
    std::vector<float> depth, motion, out;
    Inputs inputs;

    StaticFrame(int w, int h, unsigned seed)
        : a(w, h, {true, true, false, false}, 2 * seed + 1),
          b(w, h, {true, true, false, false}, 2 * seed + 2),
          depth(size_t(w) * h, 1.0f),
          motion(2 * size_t(w) * h, 0.0f),
          out(3 * size_t(w) * h),
          inputs(inputs_of(a, b)) {
        for (Half half : kBothHalves)
            inputs.view(half, BufferKind::Depth) = ImageView::interleaved(depth.data(), w, h, 1);
        inputs.motion = ImageView::interleaved(motion.data(), w, h, 2);
    }
    MutableImageView dst() {
        return MutableImageView::interleaved(out.data(), a.width, a.height, 3);
    }
    // relMSE of the output against the content RandomFrame's noisy images have as expectation.
    double error() const {
        double sum = 0.0;
        for (int y = 0; y < a.height; ++y)
            for (int x = 0; x < a.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    const float fx = float(x) / float(a.width), fy = float(y) / float(a.height);
                    const double truth = 0.3 + 0.5 * fx * (c + 1) / 3.0 + 0.2 * fy;
                    const double d = out[3 * (size_t(y) * a.width + x) + c] - truth;
                    sum += d * d / (truth * truth + 1e-2);
                }
        return sum / (3.0 * a.width * a.height);
    }
};

Options without_history() {
    Options o = quick_sequence_options();
    o.temporal_history = false;
    return o;
}

// Corrects frames 1..count of a static scene in order, each from the state of the one
// before; returns the last frame's error and fills `report` with its report.
double last_error(int count, const Options& o, Report& report) {
    ModelState state;
    double error = 0.0;
    for (int t = 1; t <= count; ++t) {
        StaticFrame f(48, 48, unsigned(t));
        state = correct_frame(f, o, t > 1 ? &state : nullptr, &report);
        error = f.error();
    }
    return error;
}

TEST(TemporalHistory, OnAStaticSceneTheHistoryAveragesTheNoiseAway) {
    Report with, without;
    const double e_with = last_error(4, quick_sequence_options(), with);
    const double e_without = last_error(4, without_history(), without);
    EXPECT_TRUE(with.temporal_history_used);
    EXPECT_GT(with.temporal_history_share, 0.2);
    EXPECT_FALSE(without.temporal_history_used);
    EXPECT_EQ(without.temporal_history_share, 0.0);
    EXPECT_LT(e_with, 0.8 * e_without) << "with " << e_with << ", without " << e_without;
}

TEST(TemporalHistory, WithoutAMotionPassItIsNotUsedAndChangesNoBit) {
    StaticFrame first(48, 48, 1);
    const ModelState state = correct_frame(first, quick_sequence_options());
    ASSERT_FALSE(state.history.empty());
    StaticFrame x(48, 48, 2), y(48, 48, 2);
    x.inputs.motion = ImageView{};
    Report report;
    correct_frame(x, quick_sequence_options(), &state, &report);
    correct_frame(y, without_history(), &state);
    EXPECT_FALSE(report.temporal_history_used);
    EXPECT_EQ(x.out, y.out);
}

TEST(TemporalHistory, AHistoryFarFromThisFrameIsNotTaken) {
    StaticFrame first(48, 48, 1);
    ModelState state = correct_frame(first, quick_sequence_options());
    for (size_t i = 0; i < 3 * state.history.size() / 4; ++i) state.history[i] *= 20.0f;
    StaticFrame x(48, 48, 2), y(48, 48, 2);
    Report report;
    correct_frame(x, quick_sequence_options(), &state, &report);
    correct_frame(y, without_history(), &state);
    EXPECT_TRUE(report.temporal_history_used);
    EXPECT_EQ(report.temporal_history_share, 0.0);
    EXPECT_EQ(x.out, y.out);
}

TEST(TemporalHistory, TheStateCarriesTheOutputAndDepthThroughItsBytes) {
    StaticFrame f(48, 48, 1);
    const ModelState state = correct_frame(f, quick_sequence_options());
    ASSERT_EQ(state.history_width, 48);
    ASSERT_EQ(state.history.size(), 4u * 48 * 48);
    for (size_t i = 0; i < 48 * 48; ++i) {
        EXPECT_EQ(state.history[i], f.out[3 * i]);  // R plane = the output's R
        EXPECT_EQ(state.history[3 * 48 * 48 + i], 1.0f);
    }
    const std::optional<ModelState> back = parse_model_state(model_state_bytes(state));
    ASSERT_TRUE(back);
    EXPECT_EQ(back->history, state.history);
    EXPECT_EQ(back->history_height, 48);
    StaticFrame no_depth(48, 48, 1);
    for (Half h : kBothHalves) no_depth.inputs.view(h, BufferKind::Depth) = ImageView{};
    EXPECT_TRUE(correct_frame(no_depth, quick_sequence_options()).history.empty());
}

TEST(TemporalHistory, AStateOfAnotherResolutionIsRefusedNamingWarmStart) {
    StaticFrame f(48, 48, 1);
    const ModelState state = correct_frame(f, quick_sequence_options());
    StaticFrame bigger(64, 48, 2);
    bigger.inputs.warm_start = &state;
    const Status s = correct(bigger.dst(), bigger.inputs, quick_sequence_options());
    EXPECT_EQ(s.code, Status::Code::InvalidArgument);
    EXPECT_NE(s.message.find("warm_start holds the output of a 48x48 frame"), std::string::npos)
        << s.message;
}

TEST(TemporalHistory, AMotionPassOfAnotherSizeOrOneChannelIsRefusedByName) {
    StaticFrame f(48, 48, 1);
    std::vector<float> small(2 * 40 * 48);
    f.inputs.motion = ImageView::interleaved(small.data(), 40, 48, 2);
    Status s = correct(f.dst(), f.inputs, quick_sequence_options());
    EXPECT_NE(s.message.find("motion is 40x48 but noisy_a is 48x48"), std::string::npos)
        << s.message;
    f.inputs.motion = ImageView::interleaved(f.motion.data(), 48, 48, 1);
    s = correct(f.dst(), f.inputs, quick_sequence_options());
    EXPECT_NE(s.message.find("motion needs at least 2 channels"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace sspc::testing
