// SPDX-License-Identifier: GPL-3.0-or-later
// The reference-free error estimate (docs/METHOD.md, the loss's identity), and the safety net
// built on it.
//
// A candidate image c computed from half h alone (its noisy y_h, denoised z_h, features) is
// independent of the other half's noise, so with y_o the other half's noisy image
//     E[(c - y_o)^2] = (c - mu)^2 + var(y_o),
// and for two halves of equal budget E[(y_h - y_o)^2] / 2 = var(y_o). Per pixel and channel
//     e = ((c - y_o)^2 - (y_h - y_o)^2 / 2) / (d^2 + 1e-2),
// d = the 5x5 box mean of mean_rgb(z_bar), z_bar = (z_A + z_B) / 2, therefore has the
// expectation (c - mu)^2 / (d^2 + 1e-2), up to the small dependence of d on y_o: the relMSE
// of c against the render's expected value mu, with the denoised images, smoothed, standing
// in for the reference in the denominator (why smoothed: error_estimate.cpp). Single
// pixels are very noisy (e can be negative, fireflies dominate); means over many pixels are less
// so, and the difference of two candidates scored against the same y_o much less still. What it
// cannot see: any difference between mu and a reference rendered otherwise. The estimate is of a
// half-budget image (the output averages two halves, and is better).
#pragma once

#include <vector>

#include "half_frame.hpp"

namespace sspc {

struct MovedHistory;  // temporal_history.hpp

/// The estimate's per-pixel weight 1 / (3 (d^2 + 1e-2)) for the frame's halves `a` and `b`
/// (one plane of the image's size; the same for either order): what every estimate_error()
/// and safety_net() call of the frame takes as `relative`. Compute it once per frame.
std::vector<float> relative_weights(const HalfFrame& a, const HalfFrame& b);

/// Writes the per-pixel estimate e (summed over RGB, divided by 3) of the candidate image
/// `candidate` (3 planes, R G B, of the image's size, computed from `half` alone) into
/// `dst` (one plane of the image's size). `other` is the other half of the frame.
void estimate_error(float* dst, const float* candidate, const HalfFrame& half,
                    const HalfFrame& other, const std::vector<float>& relative);

/// The estimate of a half's own noisy and denoised images (which depend on that half only).
enum class HalfImage { Noisy, Denoised };
void estimate_error(float* dst, HalfImage image, const HalfFrame& half, const HalfFrame& other,
                    const std::vector<float>& relative);

/// Mean of `map` (one plane of the image's size) over the pixels where `mask` is nonzero
/// (nullptr: every pixel), summed in a fixed order. Returns 0 for an empty mask.
double masked_mean(const std::vector<float>& map, const std::vector<unsigned char>* mask);

/// The safety net's choice between the correction and the denoised image.
struct SafetyNet {
    /// Per tile of `tile`² pixels (row-major, the last row and column may be smaller): alpha
    /// in [0, 1], the output being alpha * g_h + (1 - alpha) * z_h.
    std::vector<float> weights;
    /// The correction was not estimated clearly better than the denoised image over the
    /// whole frame, so every weight is 0.
    bool whole_frame_denoised = false;
};

/// The safety net for the corrected halves `corrected_a`/`_b` (g_A and g_B, 3 planes each):
/// per tile the alpha minimising the estimated error of alpha * g_h + (1 - alpha) * z_h
/// summed over both halves, each estimate against the other half's noisy image capped at a
/// few times the local denoised brightness; and all alphas 0 when the whole frame's estimated
/// gain is within the estimate's noise (error_estimate.cpp says why). A tile where g equals z
/// everywhere gets alpha 1.
SafetyNet safety_net(const float* corrected_a, const float* corrected_b, const HalfFrame& a,
                     const HalfFrame& b, const std::vector<float>& relative, int tile);

/// Replaces `corrected` (3 planes of half h) by alpha * g_h + (1 - alpha) * z_h, alpha from
/// `weights` (SafetyNet::weights).
void apply_safety_net(float* corrected, const HalfFrame& half, const std::vector<float>& weights,
                      int tile);

/// The temporal history's choice (Options::temporal_history): per tile of `tile`², the
/// alpha in [0, 1] minimising the estimated error of p + alpha * (g_h - p) summed over both
/// halves, p the previous frame's output moved into this frame, over the pixels where it is
/// valid (elsewhere g is kept). Same estimate and cap as safety_net().
std::vector<float> history_weights(const float* corrected_a, const float* corrected_b,
                                   const MovedHistory& history, const HalfFrame& a,
                                   const HalfFrame& b, const std::vector<float>& relative,
                                   int tile);

/// Replaces `corrected` (3 planes of width × height) by p + alpha * (g - p) where the history
/// is valid, alpha from `weights` (history_weights()).
void apply_history(float* corrected, const MovedHistory& history, int width, int height,
                   const std::vector<float>& weights, int tile);

}  // namespace sspc
