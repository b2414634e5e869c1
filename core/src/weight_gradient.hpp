// SPDX-License-Identifier: GPL-3.0-or-later
// The weight and bias gradient of a 3×3 convolution (stride 1, zero padding 1) over one
// image, by Winograd's F(4×4, 3×3), for the parameter network's training where it beats oneDNN's
// (benchmarks/RESULTS.md, "The weight gradient" and "Winograd's convolution").
#pragma once

#include <cstddef>

#include "blocked_image.hpp"

namespace sspc {

/// Floats of the partial gradient weight_gradient() writes for these channel counts.
std::size_t weight_gradient_floats(int inputs, int outputs);

/// Rows [row_begin, row_end) of output pixels' share of the weight gradient (row_begin a
/// multiple of kImageTileRows, row_end too or the height, as band_first_row()'s are),
/// dW[o][i][ky][kx] = sum over those pixels of G[o](y, x) X[i](y + ky - 1, x + kx - 1)
/// (X zero outside the image), and of the bias gradient, db[o] = sum over those pixels of
/// G[o](y, x), written (not added) to `partial` in the kernel's own layout
/// (weight_gradient_floats() floats); add_to_oihw() and add_to_bias() take a sum of
/// partials out of it. X and G must be of the same height and width.
/// Single-threaded; the sum over pixels is in a fixed order, so the bits depend only on
/// the inputs and the rows.
void weight_gradient(float* partial, const BlockedImage& x, const BlockedImage& g, int row_begin,
                     int row_end);

/// Adds a partial (or a sum of partials) of weight_gradient() to `oihw`, the gradient of
/// the outputs × inputs × 3 × 3 weights.
void add_to_oihw(float* oihw, const float* partial, int inputs, int outputs);

/// Adds a partial's (or a sum of partials') bias gradient to `bias`, `outputs` floats.
void add_to_bias(float* bias, const float* partial, int inputs, int outputs);

}  // namespace sspc
