// SPDX-License-Identifier: GPL-3.0-or-later
#include "temporal_history.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace sspc {

namespace {

// Depths that differ by more than this fraction are different surfaces: a point that moved
// out from behind another (disoccluded), or a fetch across an edge, whose bilinear mix of
// the two sides' depths matches neither.
constexpr float kDepthTolerance = 0.03f;

}  // namespace

MovedHistory move_history(const ModelState& state, const ImageView& motion,
                          const std::vector<float>& depth) {
    const int w = motion.width, h = motion.height;
    const int pw = state.history_width, ph = state.history_height;
    const size_t plane = size_t(w) * h, previous_plane = size_t(pw) * ph;
    MovedHistory moved{std::vector<float>(3 * plane, 0.0f), std::vector<unsigned char>(plane, 0)};
#pragma omp parallel for schedule(static)
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            // Rows run downwards here and upwards in the motion pass.
            const float px = float(x) + motion.at(x, y, 0), py = float(y) - motion.at(x, y, 1);
            if (!(px >= 0.0f && py >= 0.0f && px <= float(pw - 1) && py <= float(ph - 1)))
                continue;  // off screen in the previous frame, or not finite
            const int x0 = std::clamp(int(px), 0, std::max(pw - 2, 0));
            const int y0 = std::clamp(int(py), 0, std::max(ph - 2, 0));
            const int x1 = std::min(x0 + 1, pw - 1), y1 = std::min(y0 + 1, ph - 1);
            const float fx = px - float(x0), fy = py - float(y0);
            auto fetch = [&](int p) {
                const float* q = state.history.data() + size_t(p) * previous_plane;
                const float top =
                    q[size_t(y0) * pw + x0] * (1.0f - fx) + q[size_t(y0) * pw + x1] * fx;
                const float bottom =
                    q[size_t(y1) * pw + x0] * (1.0f - fx) + q[size_t(y1) * pw + x1] * fx;
                return top * (1.0f - fy) + bottom * fy;
            };
            const size_t i = size_t(y) * w + x;
            const float d = depth[i], previous_depth = fetch(3);
            if (!(std::abs(previous_depth - d) <= kDepthTolerance * std::abs(d))) continue;
            for (int c = 0; c < 3; ++c) moved.image[c * plane + i] = fetch(c);
            moved.valid[i] = 1;
        }
    return moved;
}

}  // namespace sspc
