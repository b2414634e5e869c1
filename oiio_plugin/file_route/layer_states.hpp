// SPDX-License-Identifier: GPL-3.0-or-later
// The networks one frame trained, one per corrected view layer: what --save-state writes and
// --warm-start reads, so that the next frame of an animation starts from them.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sspc/model_state.hpp"

namespace sspc::file_route {

/// One trained network per view layer ("" for a frame given as separate files).
struct LayerStates {
    std::vector<std::pair<std::string, sspc::ModelState>> layers;

    /// The state of `view_layer`, or nullptr.
    const sspc::ModelState* find(std::string_view view_layer) const;
    /// The layer names, for messages: "'ViewLayer', 'Fog'".
    std::string names() const;
};

/// The file's bytes: a header, then each layer's name and sspc::model_state_bytes().
std::string layer_states_bytes(const LayerStates& states);

/// Reads a file layer_states_bytes() wrote. Returns false with `error` naming the file and
/// what is wrong with it ("s.sspcstate: not an sspc state file", "... truncated").
bool read_layer_states(const std::string& path, LayerStates& states, std::string& error);

}  // namespace sspc::file_route
