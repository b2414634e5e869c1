// SPDX-License-Identifier: GPL-3.0-or-later
// A frame with every buffer sspc reads (noisy, denoised, albedo, normal, visibility, depth, for
// both halves), mutable buffer by buffer, so that a test can plant an extreme value in exactly
// the buffers it names and then run correct() on it.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "random_frame.hpp"
#include "sspc/sspc.hpp"

namespace sspc::testing {

/// Every buffer of a frame, each with the name the report gives it ("noisy_a", "depth_b", ...):
/// kind by kind (sspc::BufferKind's order), A before B.
enum class Buffer {
    NoisyA,
    NoisyB,
    DenoisedA,
    DenoisedB,
    AlbedoA,
    AlbedoB,
    NormalA,
    NormalB,
    VisibilityA,
    VisibilityB,
    DepthA,
    DepthB,
    Count
};

inline BufferKind kind_of(Buffer b) { return BufferKind(int(b) / 2); }
inline Half half_of(Buffer b) { return Half(int(b) % 2); }

inline std::string buffer_name(Buffer b) { return sspc::buffer_name(half_of(b), kind_of(b)); }

inline int buffer_channels(Buffer b) { return buffer_kind_channels(kind_of(b)); }

/// All buffers of both halves, interleaved float32, of render-like random content
/// (RandomFrame's, plus a depth ramp).
struct ExtremeFrame {
    int width, height;
    std::vector<float> buffers[int(Buffer::Count)];

    ExtremeFrame(int w, int h, unsigned seed = 1) : width(w), height(h) {
        const Features all{true, true, true, false};
        const RandomFrame a(w, h, all, seed), b(w, h, all, seed + 1);
        (*this)[Buffer::NoisyA] = a.noisy, (*this)[Buffer::NoisyB] = b.noisy;
        (*this)[Buffer::DenoisedA] = a.denoised, (*this)[Buffer::DenoisedB] = b.denoised;
        (*this)[Buffer::AlbedoA] = a.albedo, (*this)[Buffer::AlbedoB] = b.albedo;
        (*this)[Buffer::NormalA] = a.normal, (*this)[Buffer::NormalB] = b.normal;
        (*this)[Buffer::VisibilityA] = a.visibility, (*this)[Buffer::VisibilityB] = b.visibility;
        std::vector<float> depth(size_t(w) * h);
        for (size_t i = 0; i < depth.size(); ++i) depth[i] = 2.0f + float(i % size_t(w)) / 8.0f;
        (*this)[Buffer::DepthA] = depth, (*this)[Buffer::DepthB] = depth;
    }

    std::vector<float>& operator[](Buffer b) { return buffers[int(b)]; }
    const std::vector<float>& operator[](Buffer b) const { return buffers[int(b)]; }

    /// Sample (x, y, c) of buffer b.
    float& at(Buffer b, int x, int y, int c = 0) {
        return (*this)[b][(size_t(y) * width + x) * buffer_channels(b) + c];
    }

    /// Sets every sample of buffer b to `value`.
    void fill(Buffer b, float value) { (*this)[b].assign((*this)[b].size(), value); }

    Inputs inputs() const {
        auto v = [&](Buffer b) {
            return ImageView::interleaved((*this)[b].data(), width, height, buffer_channels(b));
        };
        Inputs in;
        for (int b = 0; b < int(Buffer::Count); ++b)
            in.view(half_of(Buffer(b)), kind_of(Buffer(b))) = v(Buffer(b));
        return in;
    }
};

inline bool is_colour(Buffer b) { return b <= Buffer::DenoisedB; }

/// What correct() promises to do to every input sample before using it (README, "Non-finite
/// input"): non-finite -> 0, then colours clamped to [0, M], features to [-M, M] with
/// M = HalfFrame::kMaxMagnitude. Returns whether anything changed.
inline bool repair(ExtremeFrame& f) {
    constexpr float m = HalfFrame::kMaxMagnitude;
    bool changed = false;
    for (int i = 0; i < int(Buffer::Count); ++i) {
        const Buffer b = Buffer(i);
        for (float& v : f[b]) {
            float r = std::isfinite(v) ? v : 0.0f;
            if (r > m) r = m;
            if (r < (is_colour(b) ? 0.0f : -m)) r = is_colour(b) ? 0.0f : -m;
            if (std::memcmp(&r, &v, sizeof r) != 0) v = r, changed = true;
        }
    }
    return changed;
}

/// What one correct() call produced.
struct Outcome {
    Status status;
    Report report;
    std::vector<float> out;  // interleaved RGB
};

inline Outcome run_correct(const ExtremeFrame& f, const Options& options) {
    Outcome r;
    r.out.assign(3 * size_t(f.width) * f.height, std::numeric_limits<float>::quiet_NaN());
    r.status = correct(MutableImageView::interleaved(r.out.data(), f.width, f.height, 3),
                       f.inputs(), options, &r.report);
    return r;
}

/// Index of the first non-finite output sample, or -1.
inline long long first_non_finite(const std::vector<float>& v) {
    for (size_t i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i])) return (long long)i;
    return -1;
}

/// True when the warm-up loss and every epoch's loss are finite.
inline bool losses_finite(const Report& r) {
    if (!std::isfinite(r.warmup_loss)) return false;
    for (double l : r.loss_per_epoch)
        if (!std::isfinite(l)) return false;
    return true;
}

inline std::string losses_text(const Report& r) {
    std::string s = "warm-up " + std::to_string(r.warmup_loss) + ", epochs";
    for (double l : r.loss_per_epoch) s += " " + std::to_string(l);
    return s;
}

}  // namespace sspc::testing
