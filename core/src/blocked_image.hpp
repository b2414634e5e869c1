// SPDX-License-Identifier: GPL-3.0-or-later
// The layout our own kernels of the parameter network read and write (blocked_convolution.hpp,
// weight_gradient.hpp): oneDNN's nChw<block>c with the block of this CPU's vector width.
#pragma once

namespace sspc {

/// One image's activations in channel blocks: `channels` channels of height×width pixels,
/// stored nChw<block>c (block after block; in each, pixel after pixel, `block` channels),
/// block = image_block(). The padding channels of the last block are 0.
struct BlockedImage {
    const float* data = nullptr;
    int channels = 0, height = 0, width = 0;
};

/// The channel block of a BlockedImage: the SIMD width of this CPU's Highway target, in
/// floats (8 for AVX2, 16 for AVX-512).
int image_block();

/// Rows our kernels take together (the height of the convolution's tiles,
/// blocked_convolution.hpp): a band of an image's rows for them starts at a multiple of it.
constexpr int kImageTileRows = 4;

/// The first row of band `band` of `bands` bands of an image's `height` rows (band `bands`:
/// the end), cut between tiles of kImageTileRows rows.
inline int band_first_row(int band, int bands, int height) {
    const int tiles = (height + kImageTileRows - 1) / kImageTileRows;
    const int row = kImageTileRows * (band * tiles / bands);
    return row < height ? row : height;
}

}  // namespace sspc
