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

/// The smallest rectangle containing every patch and the image, grown by `margin` pixels.
Region patch_domain(int width, int height, int size, int stride, int margin);

}  // namespace sspc
