// SPDX-License-Identifier: GPL-3.0-or-later
// The previous frame's output moved into this frame along the motion pass: what
// Options::temporal_history blends the corrected halves towards (error_estimate.hpp).
#pragma once

#include <vector>

#include "sspc/image_view.hpp"
#include "sspc/model_state.hpp"

namespace sspc {

/// The previous output at each pixel's position in the previous frame, and where it shows
/// the same surface.
struct MovedHistory {
    std::vector<float> image;          ///< 3 planes (R, G, B) of this frame's size
    std::vector<unsigned char> valid;  ///< one plane: 1 where `image` may be used
};

/// Fetches the state's history (ModelState::history, the previous frame's size) at
/// (x + X, y + Y) of each pixel, X and Y the motion pass's first two channels (Blender's
/// Vector pass: pixels towards the previous frame, Y upwards), bilinearly. A pixel is valid
/// where that position lies inside the previous frame and the depth fetched there agrees with
/// `depth` (this frame's, one plane) within a few per cent: elsewhere the surface was hidden,
/// off screen, or the motion pass is not finite.
MovedHistory move_history(const ModelState& state, const ImageView& motion,
                          const std::vector<float>& depth);

}  // namespace sspc
