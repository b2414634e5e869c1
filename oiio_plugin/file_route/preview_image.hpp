// SPDX-License-Identifier: GPL-3.0-or-later
// The --preview picture: noisy | denoised | corrected | reference side by side, one row per
// view layer, through an OpenColorIO view transform.
#pragma once

#include <OpenImageIO/filesystem.h>

#include <string>
#include <vector>

#include "layer_outcome.hpp"
#include "request_colour.hpp"

namespace sspc::file_route {

/// Writes the preview of `layers` (their scene-linear noisy mean, denoised mean, corrected and,
/// when present, reference images, 4 px apart) to `path` as 8-bit through the preview's view
/// transform (`colour`), in the format `format_name` (e.g. "png"), through `file` (e.g. a
/// CheckedOutputProxy). Returns false with `error` naming the file.
bool write_preview(OIIO::Filesystem::IOProxy& file, const std::string& path,
                   const std::string& format_name, const std::vector<LayerOutcome>& layers,
                   const RequestColour& colour, std::string& error);

}  // namespace sspc::file_route
