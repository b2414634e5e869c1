// SPDX-License-Identifier: GPL-3.0-or-later
// Training one parameter network (or, held out, two) for one model of the combination, and
// applying it to the frame: the training loop of METHOD.md, shared by every preset.
#pragma once

#include <string>
#include <vector>

#include "combination.hpp"
#include "half_frame.hpp"
#include "run_progress.hpp"
#include "sspc/model_state.hpp"
#include "sspc/options.hpp"
#include "stage_timer.hpp"

namespace sspc {

/// Both halves of the frame, extended for the largest window any model will use.
struct Frame {
    HalfFrame a, b;
    int width = 0, height = 0;
    float learning_rate = 0.0f;   ///< lr = scale * sqrt(mean((y_A - y_B)^2 / 4))
    std::vector<float> relative;  ///< relative_weights(a, b): what every estimate weighs by
};

/// What a model is: the choices `auto` makes; everything else comes from the options.
struct Model {
    int window = 19;
    int hidden_layers = 8;
    int hidden_width = 16;
    Features features;  ///< a subset of the frame's
    /// e.g. "window 13, 8x16 network, albedo+normal+visibility".
    std::string describe() const;
};

/// A trained model applied to the frame.
struct TrainedModel {
    Model model;
    std::vector<float> corrected_a, corrected_b;  ///< g_A and g_B: 3 planes each
    /// Estimated relMSE of the corrected halves (error_estimate.hpp): on held-out tiles
    /// only when options.held_out (unbiased), else over every pixel (in-sample, optimistic).
    double estimate = 0.0;
    std::vector<double> loss_per_epoch;      ///< mean over the networks when held out
    std::vector<double> estimate_per_epoch;  ///< held out only
    double warmup_loss = 0.0;
    bool held_out = false;         ///< trained held out (false when the frame has a single tile)
    int epochs_run = 0;            ///< most epochs any network trained (early stopping ends sooner)
    std::vector<int> best_epochs;  ///< per network, the epoch kept (1-based; 0: untrained)
    int adam_steps = 0;
    int inference_slabs = 0;           ///< slabs of rows per inference (Options::memory_budget)
    long long network_parameters = 0;  ///< of one network
    int network_inputs = 0, network_outputs = 0;
    double seconds = 0.0;
    /// Held out, two networks each predict the other's fold; train_network() trains them
    /// one at a time, so that a search can compare models by their first network alone.
    int networks() const { return held_out ? 2 : 1; }
    int networks_trained = 0;
    std::vector<std::vector<double>> network_losses;  ///< per trained network, per epoch
    std::vector<unsigned char> predicted;             ///< per pixel: a trained network predicted it
    /// Where the first network starts (nullptr: a fresh initialisation and the warm-up step).
    const ModelState* warm_start = nullptr;
    /// The network that corrects the frame, for the next frame's warm start: the one network,
    /// or held out the first at its best epoch.
    ModelState state;
};

/// The model the options make with the features `given` (what a fixed preset trains, and
/// where `auto`'s search starts).
Model options_model(const Options& options, const Features& given);

/// The model a warm start's state is of.
Model model_of(const ModelState& state);

/// The network's input planes for a feature set, in METHOD.md's order
/// concat[y, albedo, visibility, normal, z], then depth.
std::vector<Plane> network_planes(const Features& features);

/// Units of work (run_progress.hpp) train_model() reports for these options.
int training_units(const Options& options, int width, int height);

/// Units of work one train_network() call reports (training_units() over the networks).
int network_units(const Options& options, int width, int height);

/// The estimated relMSE (error_estimate.hpp) of the corrected halves g_A, g_B (3 planes
/// each) over the pixels where `mask` (one byte per pixel) is nonzero.
double estimate_over(const std::vector<float>& corrected_a, const std::vector<float>& corrected_b,
                     const Frame& frame, const std::vector<unsigned char>& mask);

/// Resets `result` to `model`, untrained: nothing predicted, every output pixel zero. With
/// `warm_start`, the first network starts from that state (of the same model).
void start_model(TrainedModel& result, const Frame& frame, const Model& model,
                 const Options& options, const ModelState* warm_start = nullptr);

/// Trains the next untrained network of `result` as `options` say (early stopping when held
/// out), writes its output into the pixels it predicts (held out: the other fold's; else
/// every pixel) and updates the estimate, over every pixel predicted so far, and the losses.
/// Returns false when the run was cancelled (`result` is then incomplete).
bool train_network(TrainedModel& result, const Frame& frame, const Options& options,
                   StageTimer& timer, RunProgress& progress);

/// start_model() and train_network() for every network: `model` trained on `frame` and
/// applied to both halves. Returns false when the run was cancelled.
bool train_model(TrainedModel& result, const Frame& frame, const Model& model,
                 const Options& options, StageTimer& timer, RunProgress& progress,
                 const ModelState* warm_start = nullptr);

}  // namespace sspc
