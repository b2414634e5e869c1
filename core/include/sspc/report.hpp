// What a correction did: timings, losses, features, the non-finite values it repaired.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "sspc/options.hpp"

namespace sspc {

/// How many non-finite samples one input buffer held (each is replaced by 0).
struct NonFiniteCount {
    std::string buffer;  ///< e.g. "noisy_a", "normal_b"
    long long nan = 0;
    long long inf = 0;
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
    long long network_parameters = 0;
    int network_inputs = 0;   ///< input channels of the parameter network
    int network_outputs = 0;  ///< parameter channels (slopes, bandwidths, centre weight)
    int threads = 0;
    std::string simd_target;  ///< the Highway target the combination ran on, e.g. "AVX3"
    std::vector<NonFiniteCount> non_finite;  ///< only buffers that had any

    /// The report as a JSON object (stable keys; used by the CLI, Python and Blender).
    std::string to_json() const;
};

}  // namespace sspc
