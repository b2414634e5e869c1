// SPDX-License-Identifier: GPL-3.0-or-later
#include "patch_grid.hpp"

#include <algorithm>

namespace sspc {

std::vector<Region> patch_grid(int width, int height, int size, int stride) {
    const int nx = (width + stride - 1) / stride, ny = (height + stride - 1) / stride;
    const int sx = (width - nx * stride) / 2, sy = (height - ny * stride) / 2;
    std::vector<Region> patches;
    patches.reserve(size_t(nx) * ny);
    for (int py = 0; py < ny; ++py)
        for (int px = 0; px < nx; ++px)
            patches.push_back({sx + stride * px, sy + stride * py, size, size});
    return patches;
}

Region patch_domain(int width, int height, int size, int stride, int margin) {
    int x0 = 0, y0 = 0, x1 = width, y1 = height;
    for (const Region& p : patch_grid(width, height, size, stride)) {
        x0 = std::min(x0, p.x), y0 = std::min(y0, p.y);
        x1 = std::max(x1, p.x + p.width), y1 = std::max(y1, p.y + p.height);
    }
    return {x0 - margin, y0 - margin, x1 - x0 + 2 * margin, y1 - y0 + 2 * margin};
}

}  // namespace sspc
