// SPDX-License-Identifier: GPL-3.0-or-later
// What every correction of an extreme frame must satisfy, and the extreme values the suites
// plant: NaN/Inf patterns and fireflies.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "extreme_frame.hpp"

namespace sspc::testing {

constexpr int kExtremeWidth = 16, kExtremeHeight = 12;  // non-square, past one SIMD vector
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

/// The preset with one training patch that covers the frame. On a 16x12 frame every preset
/// trains on a single patch anyway (its patch grid has one cell); the preset's own 128²
/// patch would be this frame mirrored over eight to ten times in each direction: the same
/// values at 64 times the cost. Patch and stride 16 put the one patch at (0, -2), covering
/// the frame. Everything else (epochs, window, network, warm-up, learning rate, batch) is
/// the preset's own. One thread: a frame this small gains nothing from two, and on a loaded
/// machine OpenMP's barriers would then dominate the run time. Depth on: the frames give
/// every buffer, and every one must survive the extremes. Dependent halves allowed: several
/// extremes (a constant frame, a pure emitter, yA = yB) have two equal noisy images.
inline Options preset_on_small_frame(const std::string& name, Setting setting) {
    Options o = *preset(name);
    o.use_depth = true;
    o.allow_dependent_halves = true;
    o.setting = setting;
    o.patch_size = 16;
    o.patch_stride = 16;
    o.threads = 1;
    return o;
}

/// NaN at three samples, +Inf at two and -Inf at one, at corners, edges and inside: the
/// report must then say {buffer, nan 3, inf 3}.
inline void plant_non_finite(ExtremeFrame& f, Buffer b) {
    const int last = buffer_channels(b) - 1, w = f.width, h = f.height;
    f.at(b, 0, 0, 0) = kNaN;
    f.at(b, w - 1, h - 1, last) = kNaN;
    f.at(b, 7, 5, std::min(1, last)) = kNaN;
    f.at(b, 5, 2, 0) = kInf;
    f.at(b, 0, h - 1, last) = kInf;
    f.at(b, w - 1, 0, 0) = -kInf;
}

/// Single-pixel fireflies of `magnitude` in both noisy halves (white and coloured), and the
/// kind a denoiser lets through in the denoised images.
inline void plant_fireflies(ExtremeFrame& f, float magnitude) {
    for (int c = 0; c < 3; ++c) f.at(Buffer::NoisyA, 3, 4, c) = magnitude;
    f.at(Buffer::NoisyA, 13, 2, 2) = magnitude;
    f.at(Buffer::NoisyB, 11, 8, 1) = magnitude;
    for (int c = 0; c < 3; ++c) f.at(Buffer::DenoisedA, 8, 8, c) = magnitude;
    f.at(Buffer::DenoisedB, 2, 10, 0) = magnitude;
}

/// Fireflies of 1e4, 1e8 and FLT_MAX/4 side by side, in both halves.
inline void plant_firefly_set(ExtremeFrame& f) {
    f.at(Buffer::NoisyA, 3, 4, 0) = 1e4f;
    f.at(Buffer::NoisyA, 12, 9, 1) = 1e8f;
    for (int c = 0; c < 3; ++c) f.at(Buffer::NoisyA, 14, 3, c) = FLT_MAX / 4;
    f.at(Buffer::NoisyB, 10, 10, 2) = 1e4f;
    for (int c = 0; c < 3; ++c) f.at(Buffer::NoisyB, 5, 7, c) = 1e8f;
    f.at(Buffer::NoisyB, 1, 3, 0) = FLT_MAX / 4;
    for (int c = 0; c < 3; ++c) f.at(Buffer::DenoisedA, 8, 8, c) = FLT_MAX / 4;
    f.at(Buffer::DenoisedB, 15, 5, 1) = 1e8f;
}

/// plant_non_finite() in every buffer, plus one pixel that is NaN in every channel of every
/// buffer (a shader that broke there).
inline void plant_non_finite_everywhere(ExtremeFrame& f) {
    for (int i = 0; i < int(Buffer::Count); ++i) {
        const Buffer b = Buffer(i);
        plant_non_finite(f, b);
        for (int c = 0; c < buffer_channels(b); ++c) f.at(b, 10, 7, c) = kNaN;
    }
}

using NonFiniteList = std::vector<NonFiniteCount>;

/// The report's counts after plant_non_finite_everywhere().
inline NonFiniteList non_finite_everywhere_counts() {
    NonFiniteList all;
    for (int i = 0; i < int(Buffer::Count); ++i)
        all.push_back({buffer_name(Buffer(i)), 3 + buffer_channels(Buffer(i)), 3});
    return all;
}

/// Entries sorted by buffer name (their order is not part of the report's contract).
inline NonFiniteList sorted(NonFiniteList v) {
    std::sort(v.begin(), v.end(),
              [](const NonFiniteCount& a, const NonFiniteCount& b) { return a.buffer < b.buffer; });
    return v;
}

inline std::string text(const NonFiniteList& v) {
    std::string s;
    for (const NonFiniteCount& c : v)
        s += c.buffer + " (nan " + std::to_string(c.nan) + ", inf " + std::to_string(c.inf) + ") ";
    return s.empty() ? "none" : s;
}

inline bool same(const NonFiniteList& a, const NonFiniteList& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i].buffer != b[i].buffer || a[i].nan != b[i].nan || a[i].inf != b[i].inf)
            return false;
    return true;
}

/// Corrects `f` and checks what every extreme must give: success, a finite non-negative
/// output, finite losses for the warm-up and every epoch, a finite learning rate, the
/// report's non-finite entries exactly `non_finite`, and, when the documented repair of
/// the inputs changes the frame, the same bits as the repaired frame (so that the repair
/// is all that happens to them). Returns the run for further checks.
inline Outcome expect_sane_correction(const ExtremeFrame& f, const Options& o,
                                      const NonFiniteList& non_finite) {
    Outcome r = run_correct(f, o);
    EXPECT_TRUE(r.status) << r.status.message;
    if (!r.status) return r;
    const long long bad = first_non_finite(r.out);
    EXPECT_EQ(bad, -1) << "output sample " << bad << " is " << r.out[size_t(std::max(bad, 0LL))];
    for (size_t i = 0; i < r.out.size(); ++i)
        if (!(r.out[i] >= 0.0f)) {
            ADD_FAILURE() << "output sample " << i << " is " << r.out[i];
            break;
        }
    EXPECT_TRUE(losses_finite(r.report)) << losses_text(r.report);
    EXPECT_EQ(r.report.loss_per_epoch.size(), size_t(o.epochs));
    EXPECT_TRUE(std::isfinite(r.report.learning_rate)) << r.report.learning_rate;
    const NonFiniteList got = sorted(r.report.non_finite), want = sorted(non_finite);
    EXPECT_TRUE(same(got, want)) << "report: " << text(got) << "\nexpected: " << text(want);

    ExtremeFrame repaired = f;
    if (repair(repaired)) {
        const Outcome rr = run_correct(repaired, o);
        EXPECT_TRUE(rr.status) << rr.status.message;
        EXPECT_TRUE(rr.report.non_finite.empty());
        EXPECT_TRUE(rr.out.size() == r.out.size() &&
                    std::memcmp(rr.out.data(), r.out.data(), r.out.size() * sizeof(float)) == 0)
            << "the output differs from the repaired frame's";
        EXPECT_EQ(rr.report.learning_rate, r.report.learning_rate);
    }
    return r;
}

}  // namespace sspc::testing
