// SPDX-License-Identifier: GPL-3.0-or-later
#include "error_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "temporal_history.hpp"

namespace sspc {

namespace {

constexpr float kDenominatorFloor = 1e-2f;  // as in the relMSE and the training loss

// The safety net's cap on the other half's noisy image, per pixel and channel:
// kTargetCap (d + kCapOffset), d the smoothed denoised brightness, the offset the relMSE
// floor's square root. See safety_net() for why; the figures behind 4 are in RESULTS.md
// ("The safety net against an OIDN input").
constexpr float kTargetCap = 4.0f;
constexpr float kCapOffset = 0.1f;
// The whole frame stays corrected only where its estimated gain over the denoised image is
// more than this many standard errors of the estimate.
constexpr double kFrameMargin = 1.0;

// d per pixel: the 5x5 box mean (edges replicated) of mean_rgb(z_bar), z_bar = (z_A + z_B) / 2.
// The box mean is there because single pixels of z_bar are a poor stand-in for the reference's
// brightness: a strong denoiser turns a firefly into a bright blob the reference does not
// have (dividing by it hid the blob's error), and misses highlights the reference has; the
// plain z_bar weight made the safety net keep such blobs (RESULTS.md, "Figures behind
// constants of the code").
std::vector<float> smoothed_denoised(const HalfFrame& a, const HalfFrame& b) {
    constexpr int kRadius = 2;
    const int w = a.width(), h = a.height();
    // mean_rgb(z_bar), then a separable box sum: rows, then columns, each in a fixed order.
    std::vector<float> mean(size_t(w) * h), rows(mean.size()), d(mean.size());
#pragma omp parallel for schedule(static)
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float m = 0.0f;
            for (int c = 0; c < 3; ++c)
                m += a.at(Plane(kDenoisedR + c), x, y)[0] + b.at(Plane(kDenoisedR + c), x, y)[0];
            mean[size_t(y) * w + x] = m / 6.0f;
        }
#pragma omp parallel for schedule(static)
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float sum = 0.0f;
            for (int dx = -kRadius; dx <= kRadius; ++dx)
                sum += mean[size_t(y) * w + size_t(std::clamp(x + dx, 0, w - 1))];
            rows[size_t(y) * w + x] = sum;
        }
    constexpr float kArea = float((2 * kRadius + 1) * (2 * kRadius + 1));
#pragma omp parallel for schedule(static)
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float sum = 0.0f;
            for (int dy = -kRadius; dy <= kRadius; ++dy)
                sum += rows[size_t(std::clamp(y + dy, 0, h - 1)) * w + x];
            d[size_t(y) * w + x] = sum / kArea;
        }
    return d;
}

}  // namespace

// Per pixel 1 / (3 (d^2 + 1e-2)): the per-channel relMSE weight, with the denoised images
// standing in for the reference. It is the same for both halves on purpose: a firefly in y_A
// brightens z_A, and a weight from z_A alone would then shrink that half's terms but not the
// other's, biasing the estimate upwards on every firefly.
std::vector<float> relative_weights(const HalfFrame& a, const HalfFrame& b) {
    std::vector<float> weights = smoothed_denoised(a, b);
    for (float& d : weights) d = 1.0f / (3.0f * (d * d + kDenominatorFloor));
    return weights;
}

namespace {

// The estimator for a candidate read through `value(c, x, y)`.
template <class Value>
void estimate_with(float* dst, const Value& value, const HalfFrame& half, const HalfFrame& other,
                   const std::vector<float>& relative) {
    const int w = half.width(), h = half.height();
#pragma omp parallel for schedule(static)
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float e = 0.0f;
            for (int c = 0; c < 3; ++c) {
                const float yo = other.at(Plane(kNoisyR + c), x, y)[0];
                const float yh = half.at(Plane(kNoisyR + c), x, y)[0];
                const float d = value(c, x, y) - yo, noise = yh - yo;
                e += d * d - 0.5f * noise * noise;
            }
            dst[size_t(y) * w + x] = e * relative[size_t(y) * w + x];
        }
}

}  // namespace

void estimate_error(float* dst, const float* candidate, const HalfFrame& half,
                    const HalfFrame& other, const std::vector<float>& relative) {
    const size_t plane = size_t(half.width()) * half.height();
    const int w = half.width();
    estimate_with(
        dst, [&](int c, int x, int y) { return candidate[c * plane + size_t(y) * w + x]; }, half,
        other, relative);
}

void estimate_error(float* dst, HalfImage image, const HalfFrame& half, const HalfFrame& other,
                    const std::vector<float>& relative) {
    const Plane first = image == HalfImage::Noisy ? kNoisyR : kDenoisedR;
    estimate_with(
        dst, [&](int c, int x, int y) { return half.at(Plane(first + c), x, y)[0]; }, half, other,
        relative);
}

double masked_mean(const std::vector<float>& map, const std::vector<unsigned char>* mask) {
    double sum = 0.0;
    size_t count = 0;
    for (size_t i = 0; i < map.size(); ++i)
        if (!mask || (*mask)[i]) sum += map[i], ++count;
    return count ? sum / double(count) : 0.0;
}

namespace {

// Per tile, the terms of the blend f + alpha (g - f) of the corrected halves g towards
// fallback images f: sum (y_o - f)(g - f) / d over sum (g - f)^2 / d (the minimiser of its
// estimated error, up to a constant), and the estimated gain of g over f,
// sum ((f - y_o)^2 - (g - y_o)^2) / d, with its variance. `fallback(half, c, x, y, i)` gives f
// (a pixel whose f is g takes no part); y_o is read capped (safety_net() says why).
struct Terms {
    double num = 0.0, den = 0.0, gain = 0.0, variance = 0.0;
    void add(const Terms& t) { num += t.num, den += t.den, gain += t.gain, variance += t.variance; }
};

template <class Fallback>
std::vector<Terms> blend_terms(const float* corrected_a, const float* corrected_b,
                               const HalfFrame& a, const HalfFrame& b,
                               const std::vector<float>& relative, int tile,
                               const Fallback& fallback) {
    const int w = a.width(), h = a.height();
    const int tx = (w + tile - 1) / tile, ty = (h + tile - 1) / tile;
    const size_t plane = size_t(w) * h;
    std::vector<float> cap = smoothed_denoised(a, b);
    for (float& d : cap) d = kTargetCap * (d + kCapOffset);
    auto pixel_terms = [&](int x, int y) {
        Terms t;
        const size_t i = size_t(y) * w + x;
        for (int half = 0; half < 2; ++half) {
            const HalfFrame& self = half ? b : a;
            const HalfFrame& other = half ? a : b;
            const float* g = half ? corrected_b : corrected_a;
            const double inv_d = relative[i];
            for (int c = 0; c < 3; ++c) {
                const double f = fallback(half, c, x, y, i);
                const double yo = std::min(other.at(Plane(kNoisyR + c), x, y)[0], cap[i]);
                const double yh = std::min(self.at(Plane(kNoisyR + c), x, y)[0], cap[i]);
                const double gf = g[c * plane + i] - f;
                t.num += (yo - f) * gf * inv_d;
                t.den += gf * gf * inv_d;
                t.gain += gf * (2.0 * yo - g[c * plane + i] - f) * inv_d;
                t.variance += 2.0 * gf * gf * inv_d * inv_d * (yh - yo) * (yh - yo);
            }
        }
        return t;
    };
    std::vector<Terms> tiles(size_t(tx) * ty);
#pragma omp parallel for schedule(static)
    for (int t = 0; t < tx * ty; ++t) {
        const int x0 = (t % tx) * tile, y0 = (t / tx) * tile;
        for (int y = y0; y < std::min(h, y0 + tile); ++y)
            for (int x = x0; x < std::min(w, x0 + tile); ++x)
                tiles[size_t(t)].add(pixel_terms(x, y));
    }
    return tiles;
}

// alpha per tile from its terms; a tile where g equals f everywhere keeps g (alpha 1).
std::vector<float> tile_alphas(const std::vector<Terms>& tiles) {
    std::vector<float> alphas(tiles.size());
    for (size_t t = 0; t < tiles.size(); ++t)
        alphas[t] =
            tiles[t].den > 0.0 ? float(std::clamp(tiles[t].num / tiles[t].den, 0.0, 1.0)) : 1.0f;
    return alphas;
}

// Replaces g by f + alpha (g - f) per pixel, alpha its tile's weight (g kept where it is 1).
template <class Fallback>
void apply_blend(float* corrected, int w, int h, const std::vector<float>& weights, int tile,
                 const Fallback& fallback) {
    const int tx = (w + tile - 1) / tile;
    const size_t plane = size_t(w) * h;
#pragma omp parallel for schedule(static)
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            const float alpha = weights[size_t(y / tile) * tx + size_t(x / tile)];
            if (alpha == 1.0f) continue;  // g exactly, not f + (g - f) rounded
            for (int c = 0; c < 3; ++c) {
                float& g = corrected[c * plane + i];
                const float f = fallback(g, c, x, y, i);
                g = f + alpha * (g - f);
            }
        }
}

}  // namespace

// The estimate compares g and z against y_o, the other half's noisy image, so one pixel where
// y_o has a firefly decides a tile, or the frame: a bright sample both halves happen to share
// makes a correction that copies it look right, one in y_o alone makes any change look right
// or wrong by chance. The net therefore reads y_o capped (kTargetCap): it can then no longer
// see a denoiser that darkened a true highlight, which only makes it keep the denoised image
// more often, the safe side. Over the frame, the correction is kept only when the estimate says
// it is better than the denoised image by more than kFrameMargin of its standard error, its
// noise being y_o's variance (estimated per pixel as (y_h - y_o)^2 / 2): against a denoiser as
// good as OIDN the tiles' choices are otherwise mostly noise.
SafetyNet safety_net(const float* corrected_a, const float* corrected_b, const HalfFrame& a,
                     const HalfFrame& b, const std::vector<float>& relative, int tile) {
    const std::vector<Terms> tiles = blend_terms(
        corrected_a, corrected_b, a, b, relative, tile, [&](int half, int c, int x, int y, size_t) {
            return double((half ? b : a).at(Plane(kDenoisedR + c), x, y)[0]);
        });
    Terms frame;  // summed in tile order: the same bits whatever the thread count
    for (const Terms& t : tiles) frame.add(t);
    SafetyNet net;
    net.whole_frame_denoised =
        frame.den > 0.0 && frame.gain <= kFrameMargin * std::sqrt(frame.variance);
    net.weights =
        net.whole_frame_denoised ? std::vector<float>(tiles.size(), 0.0f) : tile_alphas(tiles);
    return net;
}

void apply_safety_net(float* corrected, const HalfFrame& half, const std::vector<float>& weights,
                      int tile) {
    apply_blend(corrected, half.width(), half.height(), weights, tile,
                [&](float, int c, int x, int y, size_t) {
                    return half.at(Plane(kDenoisedR + c), x, y)[0];
                });
}

// Unlike the safety net's, the history's choice has no whole-frame rule: both images it
// chooses between are corrections of this frame's bias, so a tile chosen by chance costs
// little, while each tile that takes the history averages away some of the correction's noise.
std::vector<float> history_weights(const float* corrected_a, const float* corrected_b,
                                   const MovedHistory& history, const HalfFrame& a,
                                   const HalfFrame& b, const std::vector<float>& relative,
                                   int tile) {
    const size_t plane = size_t(a.width()) * a.height();
    const std::vector<Terms> tiles = blend_terms(
        corrected_a, corrected_b, a, b, relative, tile, [&](int half, int c, int, int, size_t i) {
            return double(history.valid[i] ? history.image[c * plane + i]
                                           : (half ? corrected_b : corrected_a)[c * plane + i]);
        });
    return tile_alphas(tiles);
}

void apply_history(float* corrected, const MovedHistory& history, int width, int height,
                   const std::vector<float>& weights, int tile) {
    const size_t plane = size_t(width) * height;
    apply_blend(corrected, width, height, weights, tile, [&](float g, int c, int, int, size_t i) {
        return history.valid[i] ? history.image[c * plane + i] : g;
    });
}

}  // namespace sspc
