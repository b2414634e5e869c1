// SPDX-License-Identifier: GPL-3.0-or-later
// The --preview picture: noisy | denoised | corrected | reference side by side, one row per
// view layer, through an OpenColorIO view transform, as an 8-bit PNG.
#pragma once

#include <string>
#include <vector>

#include "checked_output_proxy.hpp"
#include "layer_outcome.hpp"
#include "request_colour.hpp"

namespace sspc::file_route {

/// Writes the preview of `layers` (their scene-linear noisy mean, denoised mean, corrected and,
/// when present, reference images, 4 px apart) as an 8-bit RGB PNG through the preview's view
/// transform (`colour`) into `file`. Returns false with `error` naming the file.
bool write_preview(CheckedOutputProxy& file, const std::vector<LayerOutcome>& layers,
                   const RequestColour& colour, std::string& error);

}  // namespace sspc::file_route
