// SPDX-License-Identifier: GPL-3.0-or-later
// Image error metrics shared by every tool, so all report the same figures.
#pragma once

#include "sspc/image_view.hpp"

namespace sspc {

/// Relative MSE (the paper's relative L2): mean over pixels and the first three channels of
/// (x - ref)^2 / (mean_rgb(ref)^2 + 1e-2). Returns NaN if the sizes differ or are empty.
double relmse(const ImageView& x, const ImageView& ref);

/// Mean squared error over pixels and the first three channels; NaN on a size mismatch.
double mse(const ImageView& x, const ImageView& ref);

/// PSNR in dB with peak 1 (renders are scene-linear HDR: compare, don't read as absolute).
double psnr(const ImageView& x, const ImageView& ref);

/// Symmetric mean absolute percentage error: mean of |x - ref| / (|x| + |ref| + 1e-2).
double smape(const ImageView& x, const ImageView& ref);

/// Temporal relMSE, how far an animation's change from frame to frame is from the reference's
/// (flicker counts, motion the reference has does not): relmse(x - x_prev, ref - ref_prev),
/// the frame-to-frame differences taken pixel by pixel (no motion compensation). Returns NaN
/// if the four sizes differ or are empty.
double temporal_relmse(const ImageView& x, const ImageView& x_prev, const ImageView& ref,
                       const ImageView& ref_prev);

}  // namespace sspc
