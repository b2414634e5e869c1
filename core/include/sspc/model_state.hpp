// SPDX-License-Identifier: GPL-3.0-or-later
// A trained parameter network and its optimiser state: what one frame of an animation leaves
// for the next to start from (warm start), and what a job saves between frames.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sspc/options.hpp"

namespace sspc {

/// The network a correction trained, with the model it belongs to, and the frame's output.
/// correct() fills one through ExtraOutputs::model_state and starts from one given as
/// Inputs::warm_start.
struct ModelState {
    /// The model: the combination function, its window, the network's size and the features
    /// it reads. A warm-started frame uses exactly this model.
    Setting setting = Setting::D;
    int window = 0, hidden_layers = 0, hidden_width = 0;
    bool albedo = false, normal = false, visibility = false, depth = false;
    int network_inputs = 0, network_outputs = 0;
    /// Weights and biases layer by layer, and Adam's first and second moments in the same
    /// layout; adam_steps is Adam's step count (its bias correction goes on from there).
    std::vector<float> parameters, adam_m, adam_v;
    long long adam_steps = 0;
    /// Frames this network has been trained on: 1 after a frame trained from scratch, one
    /// more for each warm-started frame.
    int frames = 0;
    /// The frame's output and depth (4 planes of history_width × history_height: R, G, B, the
    /// mean of the halves' depth), for the next frame's Options::temporal_history; empty when
    /// the frame had no depth.
    int history_width = 0, history_height = 0;
    std::vector<float> history;

    /// False for a default-constructed state (nothing trained).
    bool empty() const { return parameters.empty(); }
    /// e.g. "setting D, window 19, 8x16 network, albedo+normal+visibility".
    std::string describe() const;
};

/// The state as bytes (a versioned binary format with a checksum) for a file or a
/// database; read back by parse_model_state() on any machine of the same endianness.
std::string model_state_bytes(const ModelState& state);

/// Reads model_state_bytes()' output. Returns std::nullopt for anything else and sets
/// `error` (when given) to what is wrong ("not an sspc model state", "truncated", ...).
std::optional<ModelState> parse_model_state(std::string_view bytes, std::string* error = nullptr);

}  // namespace sspc
