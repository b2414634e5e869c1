// SPDX-License-Identifier: GPL-3.0-or-later
// Random frames with known content for the combination and engine tests.
#pragma once

#include <algorithm>
#include <random>
#include <vector>

#include "combination_oracle.hpp"
#include "half_frame.hpp"
#include "sspc/image_view.hpp"
#include "sspc/sspc.hpp"

namespace sspc::testing {

/// One half's buffers, interleaved, filled with smooth-plus-noise content of render-like ranges.
struct RandomFrame {
    int width, height;
    Features features;
    std::vector<float> noisy, denoised, albedo, normal, visibility;

    RandomFrame(int w, int h, Features f, unsigned seed) : width(w), height(h), features(f) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        const size_t n = size_t(w) * h;
        noisy.resize(3 * n), denoised.resize(3 * n), albedo.resize(3 * n), normal.resize(3 * n);
        visibility.resize(n);
        for (size_t i = 0; i < n; ++i) {
            const float x = float(i % size_t(w)) / float(w), y = float(i / size_t(w)) / float(h);
            for (int c = 0; c < 3; ++c) {
                const float base = 0.3f + 0.5f * x * (c + 1) / 3.0f + 0.2f * y;
                denoised[3 * i + c] = base + 0.05f * u(rng);
                noisy[3 * i + c] = base * (0.4f + 1.2f * u(rng)) + (u(rng) < 0.02f ? 5.0f : 0.0f);
                albedo[3 * i + c] = (x < 0.5f ? 0.2f : 0.7f) + 0.1f * u(rng);
                normal[3 * i + c] = 2.0f * u(rng) - 1.0f;
            }
            visibility[i] = u(rng);
        }
    }

    ImageView view(const std::vector<float>& v, int channels) const {
        return ImageView::interleaved(v.data(), width, height, channels);
    }
    ImageView albedo_view() const { return features.albedo ? view(albedo, 3) : ImageView{}; }
    ImageView normal_view() const { return features.normal ? view(normal, 3) : ImageView{}; }
    ImageView visibility_view() const {
        return features.visibility ? view(visibility, 1) : ImageView{};
    }

    HalfFrame half(const Region& domain) const {
        return HalfFrame(
            {view(noisy, 3), view(denoised, 3), albedo_view(), normal_view(), visibility_view()},
            domain);
    }

    template <class T>
    OracleFrame<T> oracle() const {
        OracleFrame<T> f;
        f.width = width, f.height = height, f.features = features;
        auto fill = [&](Plane first, const std::vector<float>& src, int channels) {
            for (int c = 0; c < channels; ++c) {
                auto& p = f.planes[first + c];
                p.resize(size_t(width) * height);
                for (size_t i = 0; i < p.size(); ++i) p[i] = T(src[i * channels + c]);
            }
        };
        fill(kNoisyR, noisy, 3);
        fill(kDenoisedR, denoised, 3);
        if (features.albedo) fill(kAlbedoR, albedo, 3);
        if (features.normal) fill(kNormalX, normal, 3);
        if (features.visibility) fill(kVisibility, visibility, 1);
        return f;
    }
};

/// Two halves as correct()'s inputs: noisy, denoised and the features they have.
inline Inputs inputs_of(const RandomFrame& a, const RandomFrame& b) {
    Inputs in;
    for (Half h : kBothHalves) {
        const RandomFrame& f = h == Half::A ? a : b;
        in.view(h, BufferKind::Noisy) = f.view(f.noisy, 3);
        in.view(h, BufferKind::Denoised) = f.view(f.denoised, 3);
        in.view(h, BufferKind::Albedo) = f.albedo_view();
        in.view(h, BufferKind::Normal) = f.normal_view();
        in.view(h, BufferKind::Visibility) = f.visibility_view();
    }
    return in;
}

/// The smallest domain covering the image and `region` grown by the window radius.
inline Region domain_for(int width, int height, const Region& region, int window) {
    const int r = window / 2;
    const int x0 = std::min(0, region.x) - r, y0 = std::min(0, region.y) - r;
    const int x1 = std::max(width, region.x + region.width) + r;
    const int y1 = std::max(height, region.y + region.height) + r;
    return {x0, y0, x1 - x0, y1 - y0};
}

/// Raw network outputs in [-amplitude, amplitude], planar over `region`.
inline std::vector<float> random_params(int count, const Region& region, unsigned seed,
                                        float amplitude = 1.5f) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-amplitude, amplitude);
    std::vector<float> p(size_t(count) * region.width * region.height);
    for (float& v : p) v = u(rng);
    return p;
}

}  // namespace sspc::testing
