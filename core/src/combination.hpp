// SPDX-License-Identifier: GPL-3.0-or-later
// The combination function g (docs/METHOD.md, "Combination g") with its analytic backward.
// The network predicts per-pixel raw parameters; this unit turns them into the corrected
// colour, and in training also into the loss against the other half and its gradient.
#pragma once

#include <string>
#include <vector>

#include "half_frame.hpp"
#include "sspc/options.hpp"

namespace sspc {

/// Where each parameter sits among the network's output channels, for one setting and
/// feature set. Absent parameters are -1. The paper's setting D with albedo, normal and
/// visibility gives the 15 channels of METHOD.md: slopes z, albedo, normal (3 each),
/// bandwidths albedo, normal, visibility, noisy, denoised, then the centre weight.
struct ParamLayout {
    int slope_denoised = -1, slope_albedo = -1, slope_normal = -1;  ///< first of 3 channels
    int band_albedo = -1, band_normal = -1, band_visibility = -1;
    int band_noisy = -1, band_denoised = -1;
    int centre = -1;
    int count = 0;
    bool weighted = false;  ///< cross-bilateral weights (settings B, D)
    bool slopes = false;    ///< Eq. 2 slopes (settings C, D); else Eq. 1
    /// The features the combination reads: a subset of what the half frames hold, so that a
    /// feature can be left out without copying the frame again.
    Features features;

    static ParamLayout make(Setting setting, const Features& features);
};

/// Computes g over `region` (centre pixels, image coordinates) of `half`, with a
/// `window`×`window` neighbourhood read through the mirror rule (the half's domain must
/// cover region ± window/2). `params` holds layout.count planes of region.width×height raw
/// network outputs; `out` receives 3 planes (R, G, B) of the same size. Threads: OpenMP.
void combine(float* out, const HalfFrame& half, const ParamLayout& layout, int window,
             const Region& region, const float* params);

/// Training pass: g as above, then the per-pixel loss against the other half,
/// sum over pixels and RGB of (g - y_other)^2 / (mean_rgb(z_other)^2 + 1e-2), which it
/// returns (summed in a fixed order: bit-identical for any thread count). `grad` receives
/// layout.count planes: loss_scale × d(that sum)/d(raw params).
double combine_train(float* grad, const HalfFrame& half, const HalfFrame& other,
                     const ParamLayout& layout, int window, const Region& region,
                     const float* params, float loss_scale);

/// A run of `count` centre pixels of row `y` from column `x` (image coordinates).
struct RowSpan {
    int x = 0, y = 0, count = 0;
};

/// The training pass on `spans` only, each inside `region` (which params and grad cover, as
/// above): grad, and `pixel_loss` (optional: one region-sized plane of each pixel's term of
/// the sum, unscaled), are written at the spans' pixels and nowhere else. Returns the spans'
/// sum, in span order.
double combine_train(float* grad, float* pixel_loss, const HalfFrame& half, const HalfFrame& other,
                     const ParamLayout& layout, int window, const Region& region,
                     const std::vector<RowSpan>& spans, const float* params, float loss_scale);

/// Floating-point operations per centre pixel and neighbour of the kernel, for the
/// benchmarks' GFLOP/s (counted from the kernel's arithmetic, exp and log as their
/// polynomial evaluation). `train` adds the backward sums.
double combination_flops_per_neighbour(const ParamLayout& layout, bool train);

/// The Highway target the kernels dispatch to on this CPU, e.g. "AVX3".
std::string combination_simd_target();

}  // namespace sspc
