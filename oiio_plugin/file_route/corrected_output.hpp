// SPDX-License-Identifier: GPL-3.0-or-later
// The output EXR: seed A's channels and metadata unchanged, plus each view layer's corrected
// pass and the sspc:* metadata that records how it was made.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "layer_outcome.hpp"
#include "native_image.hpp"
#include "sspc/options.hpp"

namespace sspc::file_route {

/// "<VL>.SSPC", or "SSPC" when there is no view layer.
std::string sspc_pass_name(std::string_view view_layer);

/// Where --replace-combined keeps the original "<VL>.Combined": "<VL>.Noisy Image" when
/// Combined was the noisy input (no Cycles denoising), else "<VL>.Denoised".
std::string kept_combined_pass(std::string_view view_layer, std::string_view noisy_pass);

/// Checks before any work that --replace-combined can be done on `base` (read from
/// `filename`) for `view_layer`: Combined R G B exist and the kept name is free. Returns "" or
/// the reason, naming the file and pass.
std::string check_replace_combined(const NativeImage& base, std::string_view filename,
                                   std::string_view view_layer, std::string_view noisy_pass);

/// Adds "<VL>.SSPC.R/G/B[/A]" for every layer to `base` (in the pixel formats of the layer's
/// noisy pass when it is in `base`, else float; A is a.noisy's alpha). With
/// `replace_combined`, also copies "<VL>.Combined.*" bit-exactly to kept_combined_pass() and
/// writes the result into "<VL>.Combined.R/G/B" (A kept). Returns false with `error` when a
/// result cannot be read or a Combined channel is missing.
bool add_corrected_passes(NativeImage& base, const std::vector<LayerOutcome>& layers,
                          bool replace_combined, std::string& error);

/// Sets sspc:version, sspc:preset, one sspc:<option> per option, sspc:view_layers, and per
/// layer sspc:<VL>:inputs and sspc:<VL>:features on `header` (the output's part 0).
void add_sspc_metadata(Imf::Header& header, const sspc::Options& options,
                       const std::vector<LayerOutcome>& layers, const std::string& colorspace,
                       bool replace_combined);

}  // namespace sspc::file_route
