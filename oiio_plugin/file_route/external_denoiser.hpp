// SPDX-License-Identifier: GPL-3.0-or-later
// A denoiser the caller brings, for seed files that hold no denoised image (any renderer's
// noisy seeds): the file route hands it each half's noisy colour and guides, in scene-linear,
// and corrects what it returns. sspc.correct_files(denoiser=...) passes a Python callable
// here; sspc.oidn runs OpenImageDenoise through it.
#pragma once

#include <functional>
#include <string>

namespace sspc::file_route {

struct LayerInputs;  // frame_inputs.hpp

/// One half's images, each interleaved RGB (or XYZ) float, `width` x `height`, row by row.
struct DenoiserImages {
    int width = 0, height = 0;
    const float* noisy = nullptr;
    const float* albedo = nullptr;  ///< nullptr when the frame has no albedo
    const float* normal = nullptr;  ///< nullptr when the frame has no normal
    float* output = nullptr;        ///< where the denoised RGB goes
};

/// The denoiser: `run` fills images.output and returns "" or what went wrong; `name` says
/// what it is in reports ("sspc.oidn.denoise").
struct ExternalDenoiser {
    std::string name;
    std::function<std::string(const DenoiserImages&)> run;

    explicit operator bool() const { return bool(run); }
};

/// Makes the denoised buffer of both halves of `in` with `denoiser` from its noisy, albedo and
/// normal buffers (already scene-linear). Returns false with `error` naming the view layer
/// and half when the denoiser fails.
bool run_external_denoiser(const ExternalDenoiser& denoiser, LayerInputs& in, std::string& error);

}  // namespace sspc::file_route
