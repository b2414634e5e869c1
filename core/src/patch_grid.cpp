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

std::vector<std::vector<PatchRun>> shared_interiors(const std::vector<Region>& patches,
                                                    int margin) {
    auto deep_inside = [margin](const Region& r, int x, int y) {
        return x >= r.x + margin && x < r.x + r.width - margin && y >= r.y + margin &&
               y < r.y + r.height - margin;
    };
    std::vector<std::vector<PatchRun>> runs(patches.size());
    for (size_t i = 0; i < patches.size(); ++i) {
        const Region& p = patches[i];
        std::vector<PatchRun>& out = runs[i];
        for (int y = p.y; y < p.y + p.height; ++y)
            for (int x = p.x; x < p.x + p.width; ++x) {
                int source = -1;
                if (deep_inside(p, x, y))
                    for (size_t j = 0; j < i && source < 0; ++j)
                        if (deep_inside(patches[j], x, y)) source = int(j);
                if (!out.empty() && out.back().y == y && out.back().source == source)
                    ++out.back().count;
                else
                    out.push_back({x, y, 1, source});
            }
    }
    return runs;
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
