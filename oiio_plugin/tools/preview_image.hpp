// The --preview picture: noisy | denoised | corrected | reference side by side, one row per
// view layer, through an OpenColorIO view transform.
#pragma once

#include <OpenImageIO/filesystem.h>

#include <string>
#include <vector>

#include "color_management.hpp"
#include "layer_outcome.hpp"

namespace sspc::cli {

/// Writes the preview of `layers` (their scene-linear noisy mean, denoised mean, corrected and,
/// when present, reference images, 4 px apart) to `path` as 8-bit through `view` of `display`,
/// in the format `format_name` (e.g. "png"), through `file` (e.g. a CheckedOutputProxy).
/// Returns false with `error` naming the file.
bool write_preview(OIIO::Filesystem::IOProxy& file, const std::string& path,
                   const std::string& format_name, const std::vector<LayerOutcome>& layers,
                   const ColorManagement& colour, const std::string& display,
                   const std::string& view, std::string& error);

}  // namespace sspc::cli
