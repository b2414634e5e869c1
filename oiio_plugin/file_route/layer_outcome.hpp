// SPDX-License-Identifier: GPL-3.0-or-later
// What correcting one view layer used and produced; shared by the output, report and preview.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "reference_metrics.hpp"
#include "sspc/exr/float_planes.hpp"
#include "sspc/exr/pass_image.hpp"
#include "sspc/model_state.hpp"
#include "sspc/report.hpp"

namespace sspc::file_route {

/// One view layer's correction.
struct LayerOutcome {
    std::string view_layer;  ///< "" for unlayered separate-file inputs
    /// Where each buffer came from: {"noisy_a", "example_A.exr: ViewLayer.Combined"}, ...
    std::vector<std::pair<std::string, std::string>> sources;
    /// The noisy pass's full name in the output's base file ("ViewLayer.Combined"), or ""
    /// when seed A's noisy image came from elsewhere.
    std::string noisy_pass_in_base;
    exr::PassImage corrected;  ///< R G B [A] in the inputs' colour space
    sspc::Report report;
    sspc::ModelState state;  ///< the trained network, for the next frame's warm start
    std::optional<LayerMetrics> metrics;
    /// Scene-linear images for the preview: noisy mean, denoised mean, corrected, reference.
    exr::FloatPlanes noisy_mean, denoised_mean, corrected_linear, reference;
};

}  // namespace sspc::file_route
