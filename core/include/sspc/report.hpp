// SPDX-License-Identifier: GPL-3.0-or-later
// What a correction did: timings, losses, features, the non-finite values it repaired.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "sspc/options.hpp"
#include "sspc/record.hpp"

namespace sspc {

/// How many non-finite samples one input buffer held (each is replaced by 0).
struct NonFiniteCount {
    std::string buffer;  ///< e.g. "noisy_a", "normal_b"
    long long nan = 0;
    long long inf = 0;
};

/// Reference-free estimates of relMSE (error_estimate.hpp): each half's image scored against
/// the other half's noisy image, less the noise. They estimate the relMSE of a half-budget
/// image (the final output averages two halves and is better); use them to compare.
struct ErrorEstimates {
    bool valid = false;      ///< false before correct() ran its estimates
    double noisy = 0.0;      ///< y_A, y_B
    double denoised = 0.0;   ///< z_A, z_B
    double corrected = 0.0;  ///< g_A, g_B (before the safety net)
    double output = 0.0;     ///< what was output per half (after the safety net, if on)
    /// The corrected images were scored on pixels whose network never saw their targets
    /// (held_out): unbiased. False: scored on the training pixels, so optimistic.
    bool held_out = false;
};

/// One model the `auto` preset trained (or skipped), with its held-out estimate.
struct CandidateModel {
    std::string model;  ///< e.g. "window 13, 8x16 network, albedo+normal+visibility"
    int window = 0, hidden_layers = 0, hidden_width = 0;
    std::vector<std::string> features;
    int epochs_run = 0;  ///< epochs the longest-training network ran (early stopping)
    /// Held-out estimated relMSE of the candidate's first network on the fold it predicts,
    /// the same pixels for every candidate: what they are compared by (0 when skipped).
    /// The chosen one is then refitted on every tile or trains its second network, and
    /// ErrorEstimates::corrected is about that output.
    double estimate = 0.0;
    std::vector<double> estimate_per_epoch;  ///< the first network's, after each epoch
    double seconds = 0.0;
    std::string verdict;  ///< "chosen", "kept", "rejected", "skipped: time budget"
};

/// Filled by correct(): everything a user needs to judge and reproduce a run.
struct Report {
    Options options;                    ///< the options actually used
    std::vector<std::string> features;  ///< e.g. {"albedo", "normal", "visibility"}
    std::vector<std::pair<std::string, double>> timings;  ///< stage name -> seconds
    double total_seconds = 0.0;
    std::vector<double> loss_per_epoch;  ///< mean training loss of each epoch
    double warmup_loss = 0.0;            ///< loss of the warm-up step (when it ran)
    int adam_steps = 0;
    double learning_rate = 0.0;
    /// The largest |y_A - y_B| / (|y_A| + |y_B|) over the samples: 0 for the same image twice
    /// (refused below 1e-3 unless options.allow_dependent_halves) and for a constant frame;
    /// independent halves differ by their noise (on the order of 1 somewhere).
    double halves_difference = 0.0;
    long long network_parameters = 0;
    int network_inputs = 0;   ///< input channels of the parameter network
    int network_outputs = 0;  ///< parameter channels (slopes, bandwidths, centre weight)
    int threads = 0;
    std::string simd_target;  ///< the Highway target the combination ran on, e.g. "AVX3"
    std::vector<NonFiniteCount> non_finite;  ///< only buffers that had any
    ErrorEstimates estimates;                ///< reference-free, see ErrorEstimates
    std::vector<CandidateModel> candidates;  ///< `auto` only, in the order tried
    std::string selection;                   ///< `auto` only: what it chose and why
    /// The safety net (options.safety_net): tiles, tiles left fully corrected (weight 1),
    /// tiles returned fully to the denoised image (weight 0), the share of the output that is
    /// the denoised image (per pixel, 0 to 1), and whether the whole frame went back to it
    /// (the correction was not estimated clearly better).
    int safety_net_tiles = 0, safety_net_corrected = 0, safety_net_denoised = 0;
    double safety_net_denoised_share = 0.0;
    bool safety_net_whole_frame = false;
    /// Frames the network had been trained on before this one (Inputs::warm_start); 0: it
    /// was trained from scratch.
    int warm_start_frames = 0;
    /// Options::temporal_history: whether the previous frame's output was used (it needs a
    /// warm_start holding it, the motion pass and depth), and the share of the output taken
    /// from it (per pixel, 0 to 1).
    bool temporal_history_used = false;
    double temporal_history_share = 0.0;
    /// Inference slabs (1: the whole frame in one pass; see Options::memory_budget), and the
    /// peak resident memory of the process so far (Linux's VmHWM; 0 where unknown), inputs
    /// and anything else the process holds included.
    int inference_slabs = 0;
    long long peak_memory_bytes = 0;

    /// The report as a record (stable keys; the CLI's JSON, Python's dict and Blender's
    /// summary are made from it).
    Record to_record() const;
    /// to_record() as JSON text.
    std::string to_json() const { return to_record().to_json(); }
};

}  // namespace sspc
