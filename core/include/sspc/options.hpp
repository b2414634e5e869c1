// SPDX-License-Identifier: GPL-3.0-or-later
// Every knob of the post-correction, and the named presets that set them together.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sspc/buffer_kind.hpp"

namespace sspc {

/// The four combination functions of the supplementary's ablation (docs/METHOD.md).
/// A: Eq. 1 (y + z_c - z_i), no cross-bilateral weights; B: Eq. 1 with Eq. 3 weights;
/// C: Eq. 2 (learned slopes on z, albedo, normal), no weights; D: Eq. 2 with weights (paper).
enum class Setting { A, B, C, D };

/// Options of one correction. The defaults are the paper's (the `paper` preset).
struct Options {
    Setting setting = Setting::D;
    int window = 19;          ///< combination window side (odd, >= 1)
    int epochs = 20;          ///< passes over the shuffled patch list
    int patch_size = 128;     ///< training patch side
    int patch_stride = 64;    ///< training patch grid spacing
    int batch_size = 16;      ///< patches per Adam step
    int hidden_layers = 8;    ///< 3x3 conv + ReLU layers before the output conv
    int hidden_width = 16;    ///< filters per hidden layer
    bool warmup_step = true;  ///< the official script's extra first step on random patches
    int warmup_patches = 16;  ///< patches of that step (at most batch_size), the script's 16
    float learning_rate_scale = 0.01f;  ///< lr = scale * sqrt(mean((yA - yB)^2 / 4))
    std::uint64_t seed = 0;             ///< network initialisation and patch shuffling
    int threads = 0;                    ///< 0: OpenMP's default
    /// Make the output independent of the thread count (fixed-order reductions in the
    /// network's weight gradients). Costs some speed (benchmarks/RESULTS.md).
    bool deterministic = false;

    /// false leaves a feature out even when the inputs give it: its weight term, slope and
    /// network channels go, as if the buffer were missing (`auto` does this where a feature
    /// does not lower the estimated error, e.g. albedo and normal in volumes). The file route
    /// loads a feature's pass only when its switch is on. Depth is off by default: the paper's
    /// model has no depth input.
    bool use_albedo = true, use_normal = true, use_visibility = true;
    bool use_depth = false;

    /// Held-out training: the image is cut into patch_size² tiles (the patch grid at stride
    /// patch_size; patch_stride is ignored) coloured like a checkerboard. Two networks train,
    /// each on the tiles of one colour, and every tile is corrected by the network that never
    /// saw its targets, so the report's error estimates are unbiased there.
    bool held_out = false;
    /// With held_out: stop when the held-out estimate has not improved for this many epochs
    /// and keep the best epoch's network (0: train every epoch).
    int early_stopping_patience = 0;
    /// Blend each safety_tile² tile between the corrected and the denoised image with the
    /// weight that minimises the estimated error there (clamped to [0, 1]), so that the
    /// output is never estimated-worse than the denoised input on a tile.
    bool safety_net = false;
    int safety_tile = 16;

    /// `auto`: choose the window, the network size and the features per frame by the
    /// held-out error estimate, training each candidate with early stopping.
    bool auto_select = false;
    /// With auto_select: train the chosen model once more on every tile, in sample, for all
    /// `epochs`, and output that network's correction (the estimates are then in-sample,
    /// flagged so); false keeps the held-out networks' output, whose estimates are unbiased.
    /// Each held-out network sees half the tiles, so the refit is usually the better
    /// correction (benchmarks/RESULTS.md, "The auto preset"). A refit that fails (far
    /// worse than the held-out network on its tiles) is retried with twice the batch, then
    /// gives way to the held-out networks.
    bool refit = false;
    /// Seconds `auto` may spend (0: no limit). It always finishes the first candidate, then
    /// tries the others only while the budget allows, and keeps the best one it finished.
    double time_budget = 0.0;
    /// Correct halves that are not independent (noisy_a and noisy_b the same image, e.g. one
    /// file given twice or two renders with one seed), which correct() otherwise refuses: the
    /// method's premise is their independence, so the result and the estimates are then
    /// meaningless. For experiments.
    bool allow_dependent_halves = false;
    /// Epochs a frame trains when it starts from the previous frame's network
    /// (Inputs::warm_start), without the warm-up step; the model is then that network's.
    int warm_start_epochs = 5;
    /// In a warm-started frame whose state holds the previous frame's output (and given a
    /// motion pass and depth), blend each safety_tile² tile towards that output, moved along
    /// the motion vectors, where that lowers the estimated error: the output then flickers
    /// less from frame to frame (benchmarks/RESULTS.md, "Animation").
    bool temporal_history = true;
    /// MiB the correction may allocate beyond its inputs (0: no limit). The network then
    /// infers the frame in slabs of rows (each with the rows its convolutions reach, so the
    /// output is the same as in one pass), sized to what the frame's own buffers (which it
    /// does not bound) leave of the budget; the report gives the process's peak memory.
    int memory_budget = 1536;
    std::string preset = "paper";  ///< the preset these options started from (for reports)
};

/// Whether `options` use buffers of `kind` when a frame gives them: noisy and denoised always,
/// the features by their use_* switch.
bool uses(const Options& options, BufferKind kind);

/// Names of the presets: the fixed ones fastest first, then `auto`.
std::vector<std::string> preset_names();

/// One line describing what a preset trades, for --help texts and UIs.
std::string preset_description(std::string_view name);

/// The options of a named preset, or std::nullopt for an unknown name.
std::optional<Options> preset(std::string_view name);

/// "A".."D" for a setting, and back (std::nullopt for anything else).
char setting_name(Setting s);
std::optional<Setting> parse_setting(std::string_view name);

/// Checks that the options are usable; returns an empty string, or a message naming the
/// first bad option (e.g. "window must be odd and >= 1 (got 4)").
std::string validate(const Options& options);

}  // namespace sspc
