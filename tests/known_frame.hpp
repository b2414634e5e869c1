// SPDX-License-Identifier: GPL-3.0-or-later
// A synthetic frame whose true image is known: two independent noisy halves of it and a
// biased denoiser, for tests of the reference-free error estimate.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "error_estimate.hpp"
#include "half_frame.hpp"
#include "sspc/sspc.hpp"

namespace sspc::testing {

/// truth: smooth ramps with a few edges; noisy_h = truth + uniform noise of sd `noise` times
/// the truth (as in a render; `noise` < 0.57 keeps it positive, so the engine's clamping to
/// >= 0 changes nothing), independent per half; denoised_h = a 5x5 box blur of noisy_h
/// (smooths noise and edges: biased), or with `noise_free_denoiser` of the truth (biased but
/// free of either half's noise); albedo follows the edges, normals are constant.
struct KnownFrame {
    int width, height;
    std::vector<float> truth, noisy[2], denoised[2], albedo, normal;

    KnownFrame(int w, int h, float noise, unsigned seed, bool noise_free_denoiser = false)
        : width(w), height(h) {
        const size_t n = size_t(w) * h;
        truth.resize(3 * n), albedo.resize(3 * n), normal.assign(3 * n, 0.0f);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const size_t i = size_t(y) * w + x;
                const bool edge = (x / 16 + y / 16) % 2 == 0;
                for (int c = 0; c < 3; ++c) {
                    const float ramp = 0.2f + 0.6f * float(x) / float(w) * float(c + 1) / 3.0f;
                    truth[3 * i + c] = edge ? ramp : 2.0f * ramp + 0.5f;
                    albedo[3 * i + c] = edge ? 0.3f : 0.8f;
                }
                normal[3 * i + 2] = 1.0f;
            }
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> unit(-std::sqrt(3.0f), std::sqrt(3.0f));  // sd 1
        for (int half = 0; half < 2; ++half) {
            noisy[half].resize(3 * n);
            for (size_t i = 0; i < 3 * n; ++i)
                noisy[half][i] = truth[i] * (1.0f + noise * unit(rng));
            denoised[half].resize(3 * n);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    for (int c = 0; c < 3; ++c) {
                        float sum = 0.0f;
                        int count = 0;
                        for (int dy = -2; dy <= 2; ++dy)
                            for (int dx = -2; dx <= 2; ++dx) {
                                const int xx = std::clamp(x + dx, 0, w - 1);
                                const int yy = std::clamp(y + dy, 0, h - 1);
                                const std::vector<float>& src =
                                    noise_free_denoiser ? truth : noisy[half];
                                sum += src[3 * (size_t(yy) * w + xx) + c], ++count;
                            }
                        denoised[half][3 * (size_t(y) * w + x) + c] = sum / float(count);
                    }
        }
    }

    ImageView view(const std::vector<float>& v) const {
        return ImageView::interleaved(v.data(), width, height, 3);
    }
    Inputs inputs() const {
        Inputs in;
        for (Half h : kBothHalves) {
            in.view(h, BufferKind::Noisy) = view(noisy[size_t(h)]);
            in.view(h, BufferKind::Denoised) = view(denoised[size_t(h)]);
            in.view(h, BufferKind::Albedo) = view(albedo);
            in.view(h, BufferKind::Normal) = view(normal);
        }
        return in;
    }
    /// relMSE of an interleaved RGB image against the truth (the library's definition).
    double relmse_of(const std::vector<float>& image) const {
        return relmse(view(image), view(truth));
    }
};

// Planar RGB (3 planes) from an interleaved RGB image.
inline std::vector<float> planar(const std::vector<float>& interleaved) {
    const size_t n = interleaved.size() / 3;
    std::vector<float> p(interleaved.size());
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) p[c * n + i] = interleaved[3 * i + c];
    return p;
}

struct Halves {
    HalfFrame a, b;
    std::vector<float> relative;  // relative_weights(a, b)
    explicit Halves(const KnownFrame& f) {
        const Inputs in = f.inputs();
        const Region domain{0, 0, f.width, f.height};
        a = HalfFrame({in.view(Half::A, BufferKind::Noisy), in.view(Half::A, BufferKind::Denoised)},
                      domain);
        b = HalfFrame({in.view(Half::B, BufferKind::Noisy), in.view(Half::B, BufferKind::Denoised)},
                      domain);
        relative = relative_weights(a, b);
    }
};

struct Comparison {
    double estimate, expected, standard_error;
};

// Mean estimate vs mean expected error over the image, with the standard error of the
// difference's mean (pixels' noise is independent).
inline Comparison compare(const std::vector<float>& estimate, const std::vector<float>& expected) {
    double sum_e = 0, sum_t = 0, sum_d2 = 0;
    const double n = double(estimate.size());
    for (size_t i = 0; i < estimate.size(); ++i) sum_e += estimate[i], sum_t += expected[i];
    const double mean_d = (sum_e - sum_t) / n;
    for (size_t i = 0; i < estimate.size(); ++i) {
        const double d = estimate[i] - expected[i] - mean_d;
        sum_d2 += d * d;
    }
    return {sum_e / n, sum_t / n, std::sqrt(sum_d2 / (n - 1) / n)};
}

// What the estimate's expectation is: (c - truth)^2 / (d^2 + 1e-2), per pixel averaged over
// RGB, d the 5x5 box mean (edges replicated) of mean_rgb(z_bar), z_bar = (z_A + z_B) / 2.
inline std::vector<float> expected_error(const std::vector<float>& candidate, const KnownFrame& f) {
    const int w = f.width, h = f.height;
    const size_t n = size_t(w) * h;
    std::vector<float> mean(n), e(n);
    for (size_t i = 0; i < n; ++i) {
        float m = 0.0f;
        for (int c = 0; c < 3; ++c) m += f.denoised[0][3 * i + c] + f.denoised[1][3 * i + c];
        mean[i] = m / 6.0f;
    }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double box = 0.0;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx)
                    box += mean[size_t(std::clamp(y + dy, 0, h - 1)) * w +
                                size_t(std::clamp(x + dx, 0, w - 1))];
            const float m = float(box / 25.0);
            const size_t i = size_t(y) * w + x;
            float sum = 0.0f;
            for (int c = 0; c < 3; ++c) {
                const float d = candidate[3 * i + c] - f.truth[3 * i + c];
                sum += d * d;
            }
            e[i] = sum / (3.0f * (m * m + 1e-2f));
        }
    return e;
}

}  // namespace sspc::testing
