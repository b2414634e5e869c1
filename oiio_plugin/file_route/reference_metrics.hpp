// SPDX-License-Identifier: GPL-3.0-or-later
// The figures --reference prints: relMSE, PSNR and SMAPE of the noisy, denoised and corrected
// images of one view layer against a reference render.
#pragma once

#include <OpenImageIO/imageio.h>

#include <string>
#include <string_view>

#include "sspc/exr/float_planes.hpp"
#include "sspc/record.hpp"

namespace sspc::file_route {

/// The three error metrics of one image (sspc/metrics.hpp, so every tool agrees).
struct ImageMetrics {
    double relmse = 0.0;
    double psnr = 0.0;
    double smape = 0.0;
};

/// The metrics of one view layer.
struct LayerMetrics {
    std::string view_layer;      ///< "" when the inputs are not layered
    std::string reference_file;  ///< REF.exr
    std::string reference_pass;  ///< the pass of REF.exr compared against
    ImageMetrics noisy;          ///< of (y_A + y_B) / 2
    ImageMetrics denoised;       ///< of (z_A + z_B) / 2
    ImageMetrics corrected;      ///< of the sspc output
};

/// One view layer's scene-linear images of one frame: what the frame after it is compared
/// with (the temporal metric).
struct LayerImages {
    std::string view_layer;
    exr::FloatPlanes noisy, denoised, corrected, reference;
};

/// Temporal relMSE (sspc::temporal_relmse: relMSE of the change from one frame to the next,
/// against the reference's change) of one view layer's images.
struct TemporalMetrics {
    std::string view_layer;
    int frame = 0, previous = 0;
    double noisy = 0.0, denoised = 0.0, corrected = 0.0;
};

/// The temporal metrics of the change from `before` (frame `previous`) to `now` (`frame`).
TemporalMetrics measure_change(const LayerImages& now, const LayerImages& before, int frame,
                               int previous);

/// One line for stdout, and the record ({"from_frame", "noisy", "denoised", "corrected"}).
std::string temporal_line(const TemporalMetrics& m);
sspc::Record temporal_record(const TemporalMetrics& m);

/// relMSE, PSNR and SMAPE of `image` against `reference` (first three channels; NaN when the
/// sizes differ).
ImageMetrics measure(const exr::FloatPlanes& image, const exr::FloatPlanes& reference);

/// The pass of a reference file to compare view layer `view_layer` against: "<VL>.Combined"
/// when present, else the first pass with R, G, B channels. Returns "" with `error` naming the
/// file when there is none.
std::string reference_pass(const std::vector<std::string>& channels, std::string_view filename,
                           std::string_view view_layer, std::string& error);

/// A small table for stdout: one line per image with relMSE, PSNR and SMAPE.
std::string metrics_table(const LayerMetrics& m);

/// The metrics as a record ({"reference": ..., "noisy": {"relmse": ...}, ...}).
sspc::Record metrics_record(const LayerMetrics& m);

}  // namespace sspc::file_route
