// SPDX-License-Identifier: GPL-3.0-or-later
// The 3×3 convolution pass (stride 1, zero padding 1) over one blocked image by Winograd's
// F(4×4, 3×3), for the parameter network's layers where it beats oneDNN's direct kernels
// (benchmarks/RESULTS.md, "Winograd's convolution").
#pragma once

#include <cstddef>

#include "blocked_image.hpp"

namespace sspc {

/// Floats of a kernel packed by pack_convolution_kernel() for these channel counts.
std::size_t convolution_kernel_floats(int inputs, int outputs);

/// Writes the outputs × inputs × 3 × 3 weights `oihw` (out = sum over i and the taps of
/// oihw[o][i][ky][kx] x[i](y + ky - 1, x + kx - 1)) transformed for convolve() into
/// `packed` (convolution_kernel_floats() floats); the padding outputs of the last block get 0.
void pack_convolution_kernel(float* packed, const float* oihw, int inputs, int outputs);

/// Output rows [row_begin, row_end) of out = K * X (+ bias, then max(., 0) with `relu`; then,
/// with `gate`, 0 wherever the gate is not > 0), row_begin and row_end multiples of
/// kImageTileRows or row_end the height (band_first_row()). `out` has `outputs` channels,
/// blocked like X, and X's height and width; K comes from pack_convolution_kernel(); `bias`,
/// if given, holds the outputs padded to whole blocks with 0; `gate`, if given, is an image
/// of out's shape and layout (in the backward pass, the ReLU outputs of the layer that the
/// pass goes back into). Padding channels come out 0. Single-threaded; each output is
/// computed in a fixed order.
void convolve(float* out, const BlockedImage& x, const float* kernel, int outputs,
              const float* bias, bool relu, const float* gate, int row_begin, int row_end);

}  // namespace sspc
