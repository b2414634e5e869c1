// SPDX-License-Identifier: GPL-3.0-or-later
// The plain scalar implementation of g and of its gradient that the SIMD kernel is checked
// against, templated on the arithmetic type so that double runs give finite-difference
// quality references. Written for reading, not speed: one pixel, one neighbour at a time,
// the backward pass as a second explicit loop (not the kernel's fused sums).
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include "combination.hpp"
#include "half_frame.hpp"

namespace sspc::testing {

/// One half's buffers as planes over the image only; reads outside go through mirror_index.
template <class T>
struct OracleFrame {
    int width = 0, height = 0;
    Features features;
    std::array<std::vector<T>, kPlaneCount> planes;  // empty = absent

    T at(Plane p, int x, int y) const {
        const int mx = mirror_index(x, width), my = mirror_index(y, height);
        return planes[p][size_t(my) * width + mx];
    }
};

template <class T>
T softplus(T x) {
    return std::max(x, T(0)) + std::log1p(std::exp(-std::abs(x)));
}
template <class T>
T sigmoid(T x) {
    return T(1) / (T(1) + std::exp(-x));
}

/// The activated parameters of one pixel.
template <class T>
struct OracleParams {
    std::array<T, 3> slope_z{T(1), T(1), T(1)}, slope_a{}, slope_n{};
    T band_a = 0, band_n = 0, band_v = 0, band_y = 0, band_z = 0;
    T tau = 0;

    OracleParams(const ParamLayout& l, const T* raw) {
        auto band = [&](int c) { return T(1) / (softplus(raw[c]) * softplus(raw[c]) + T(1e-4)); };
        for (int k = 0; k < 3; ++k) {
            if (l.slope_denoised >= 0) slope_z[k] = std::tanh(raw[l.slope_denoised + k]);
            if (l.slope_albedo >= 0) slope_a[k] = std::tanh(raw[l.slope_albedo + k]);
            if (l.slope_normal >= 0) slope_n[k] = std::tanh(raw[l.slope_normal + k]);
        }
        if (l.band_albedo >= 0) band_a = band(l.band_albedo);
        if (l.band_normal >= 0) band_n = band(l.band_normal);
        if (l.band_visibility >= 0) band_v = band(l.band_visibility);
        if (l.band_noisy >= 0) band_y = band(l.band_noisy);
        if (l.band_denoised >= 0) band_z = band(l.band_denoised);
        tau = softplus(raw[l.centre]) + T(1e-4);
    }
};

/// The five distance terms between centre c and neighbour i (albedo, normal, visibility,
/// log colour, log denoised), zero for absent features.
template <class T>
std::array<T, 5> distances(const OracleFrame<T>& f, const ParamLayout& l, int cx, int cy, int ix,
                           int iy) {
    auto sq = [&](Plane p0, int n) {
        T s = 0;
        for (int k = 0; k < n; ++k) {
            const T d = f.at(Plane(p0 + k), ix, iy) - f.at(Plane(p0 + k), cx, cy);
            s += d * d;
        }
        return s;
    };
    std::array<T, 5> t{};
    if (l.band_albedo >= 0) t[0] = sq(kAlbedoR, 3);
    if (l.band_normal >= 0) t[1] = sq(kNormalX, 3);
    if (l.band_visibility >= 0) t[2] = sq(kVisibility, 1);
    t[3] = std::log1p(sq(kNoisyR, 3));
    t[4] = std::log1p(sq(kDenoisedR, 3));
    return t;
}

/// g at centre pixel (cx, cy) (image coordinates, may lie outside the image) from the raw
/// parameters `raw` of that pixel. Optionally returns the weight sum.
template <class T>
std::array<T, 3> oracle_g(const OracleFrame<T>& f, const ParamLayout& l, int window, int cx, int cy,
                          const T* raw, T* weight_sum = nullptr) {
    const OracleParams<T> p(l, raw);
    const int r = window / 2;
    T W = 0;
    std::array<T, 3> num{};
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
            const int ix = cx + dx, iy = cy + dy;
            T w = p.tau;
            if (dx != 0 || dy != 0) {
                w = 1;
                if (l.weighted) {
                    const auto t = distances(f, l, cx, cy, ix, iy);
                    w = std::exp(-(p.band_a * t[0] + p.band_n * t[1] + p.band_v * t[2] +
                                   p.band_y * t[3] + p.band_z * t[4]));
                }
            }
            W += w;
            for (int k = 0; k < 3; ++k) {
                T u = f.at(Plane(kNoisyR + k), ix, iy) -
                      p.slope_z[k] * (f.at(Plane(kDenoisedR + k), ix, iy) -
                                      f.at(Plane(kDenoisedR + k), cx, cy));
                if (l.slope_albedo >= 0)
                    u -= p.slope_a[k] *
                         (f.at(Plane(kAlbedoR + k), ix, iy) - f.at(Plane(kAlbedoR + k), cx, cy));
                if (l.slope_normal >= 0)
                    u -= p.slope_n[k] *
                         (f.at(Plane(kNormalX + k), ix, iy) - f.at(Plane(kNormalX + k), cx, cy));
                num[k] += w * u;
            }
        }
    if (weight_sum) *weight_sum = W;
    const T denom = std::max(W, T(1e-5));
    return {num[0] / denom, num[1] / denom, num[2] / denom};
}

/// The per-pixel training loss sum_k (g_k - y_other,k)^2 / (mean(z_other)^2 + 1e-2).
template <class T>
T oracle_loss(const OracleFrame<T>& f, const OracleFrame<T>& other, const ParamLayout& l,
              int window, int cx, int cy, const T* raw) {
    const auto g = oracle_g(f, l, window, cx, cy, raw);
    const T zm = (other.at(kDenoisedR, cx, cy) + other.at(kDenoisedG, cx, cy) +
                  other.at(kDenoisedB, cx, cy)) /
                 T(3);
    T loss = 0;
    for (int k = 0; k < 3; ++k) {
        const T e = g[k] - other.at(Plane(kNoisyR + k), cx, cy);
        loss += e * e / (zm * zm + T(1e-2));
    }
    return loss;
}

/// Analytic gradient of oracle_loss with respect to the raw parameters (layout.count values),
/// by the chain rule written out neighbour by neighbour in a second pass.
template <class T>
std::vector<T> oracle_loss_gradient(const OracleFrame<T>& f, const OracleFrame<T>& other,
                                    const ParamLayout& l, int window, int cx, int cy,
                                    const T* raw) {
    const OracleParams<T> p(l, raw);
    T W = 0;
    const auto g = oracle_g(f, l, window, cx, cy, raw, &W);
    const bool floor_active = W < T(1e-5);
    const T denom = std::max(W, T(1e-5));
    const T zm = (other.at(kDenoisedR, cx, cy) + other.at(kDenoisedG, cx, cy) +
                  other.at(kDenoisedB, cx, cy)) /
                 T(3);
    std::array<T, 3> G{};  // dL/dg
    for (int k = 0; k < 3; ++k)
        G[k] = T(2) * (g[k] - other.at(Plane(kNoisyR + k), cx, cy)) / (zm * zm + T(1e-2));

    std::array<T, 3> d_slope_z{}, d_slope_a{}, d_slope_n{};
    std::array<T, 5> d_band{};
    T d_tau = 0;
    const int r = window / 2;
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
            const int ix = cx + dx, iy = cy + dy;
            const bool centre = dx == 0 && dy == 0;
            std::array<T, 5> t{};
            T w = p.tau;
            if (!centre) {
                w = 1;
                if (l.weighted) {
                    t = distances(f, l, cx, cy, ix, iy);
                    w = std::exp(-(p.band_a * t[0] + p.band_n * t[1] + p.band_v * t[2] +
                                   p.band_y * t[3] + p.band_z * t[4]));
                }
            }
            // dL/dw_i = sum_k G_k (u_ik - g_k) / W (or u_ik / floor when the floor is active)
            T dL_dw = 0;
            for (int k = 0; k < 3; ++k) {
                const T dz =
                    f.at(Plane(kDenoisedR + k), ix, iy) - f.at(Plane(kDenoisedR + k), cx, cy);
                const T da = f.features.albedo ? f.at(Plane(kAlbedoR + k), ix, iy) -
                                                     f.at(Plane(kAlbedoR + k), cx, cy)
                                               : T(0);
                const T dn = f.features.normal ? f.at(Plane(kNormalX + k), ix, iy) -
                                                     f.at(Plane(kNormalX + k), cx, cy)
                                               : T(0);
                T u = f.at(Plane(kNoisyR + k), ix, iy) - p.slope_z[k] * dz;
                if (l.slope_albedo >= 0) u -= p.slope_a[k] * da;
                if (l.slope_normal >= 0) u -= p.slope_n[k] * dn;
                dL_dw += G[k] * (u - (floor_active ? T(0) : g[k])) / denom;
                d_slope_z[k] += G[k] * (-w * dz) / denom;
                d_slope_a[k] += G[k] * (-w * da) / denom;
                d_slope_n[k] += G[k] * (-w * dn) / denom;
            }
            if (centre) {
                d_tau += dL_dw;
            } else if (l.weighted) {
                for (int j = 0; j < 5; ++j) d_band[j] += dL_dw * (-t[j] * w);
            }
        }

    std::vector<T> grad(size_t(l.count), T(0));
    auto d_band_raw = [&](int c, T d) {  // b = 1 / (softplus^2 + eps)
        const T s = softplus(raw[c]), b = T(1) / (s * s + T(1e-4));
        grad[size_t(c)] = d * (-T(2) * s * sigmoid(raw[c]) * b * b);
    };
    for (int k = 0; k < 3; ++k) {
        if (l.slope_denoised >= 0)
            grad[size_t(l.slope_denoised + k)] =
                d_slope_z[k] * (T(1) - p.slope_z[k] * p.slope_z[k]);
        if (l.slope_albedo >= 0)
            grad[size_t(l.slope_albedo + k)] = d_slope_a[k] * (T(1) - p.slope_a[k] * p.slope_a[k]);
        if (l.slope_normal >= 0)
            grad[size_t(l.slope_normal + k)] = d_slope_n[k] * (T(1) - p.slope_n[k] * p.slope_n[k]);
    }
    if (l.band_albedo >= 0) d_band_raw(l.band_albedo, d_band[0]);
    if (l.band_normal >= 0) d_band_raw(l.band_normal, d_band[1]);
    if (l.band_visibility >= 0) d_band_raw(l.band_visibility, d_band[2]);
    if (l.band_noisy >= 0) d_band_raw(l.band_noisy, d_band[3]);
    if (l.band_denoised >= 0) d_band_raw(l.band_denoised, d_band[4]);
    grad[size_t(l.centre)] = d_tau * sigmoid(raw[l.centre]);
    return grad;
}

}  // namespace sspc::testing
