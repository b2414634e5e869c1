// SPDX-License-Identifier: GPL-3.0-or-later
// Where the training patches lie (METHOD.md's corner rule).
#pragma once

#include <vector>

#include "half_frame.hpp"

namespace sspc {

/// The patch grid of an image: nX = ceil(W / stride), nY = ceil(H / stride), offsets
/// (W - nX * stride) / 2 with C division (<= 0), patch (px, py) at
/// (sx + stride * px, sy + stride * py), `size` × `size`, possibly extending past the image.
/// Patches are listed row-major (index = py * nX + px).
std::vector<Region> patch_grid(int width, int height, int size, int stride);

/// A run of `count` pixels of one patch, row `y` from column `x` (image coordinates), that
/// the patch computes itself (source -1) or takes from the earlier patch `source`.
struct PatchRun {
    int x = 0, y = 0, count = 0;
    int source = -1;
};

/// For the patches of one training step, in the order it visits them: which pixels each
/// must compute and which it may take from an earlier one. The network's output at a pixel
/// lying `margin` (its receptive radius) or more inside two patches is the same in both
/// (no zero padding reaches it; bit for bit only past ParameterNetwork::bits_radius(), as
/// the roundings differ nearer the border), and so is the combination's result there (its
/// window and target read the frame at image coordinates); such a pixel is taken from the
/// first patch that has it that far inside. Each patch's runs cover it row by row, left to
/// right.
std::vector<std::vector<PatchRun>> shared_interiors(const std::vector<Region>& patches, int margin);

/// The smallest rectangle containing every patch and the image, grown by `margin` pixels.
Region patch_domain(int width, int height, int size, int stride, int margin);

}  // namespace sspc
