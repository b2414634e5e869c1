// SPDX-License-Identifier: GPL-3.0-or-later
// sspc::oiio::post_correct: the post-correction as an ImageBufAlgo-style operator.
//
//   sspc::oiio::PassBuffers a{&noisy_a, &denoised_a, &albedo_a, &normal_a};
//   sspc::oiio::PassBuffers b{&noisy_b, &denoised_b, &albedo_b, &normal_b};
//   OIIO::ImageBuf out = sspc::oiio::post_correct(a, b, *sspc::preset("fast"));
//   if (out.has_error()) std::cerr << out.geterror() << "\n";
#pragma once

#include <OpenImageIO/imagebuf.h>

#include "sspc/oiio/pass_buffers.hpp"
#include "sspc/sspc.hpp"

namespace sspc::oiio {

/// Corrects the frame whose halves are `a` and `b` (see sspc::correct) and writes the result
/// into `dst` over `roi`: channels R, G, B, plus A copied from a.noisy when it has alpha.
///
/// Every input must have a.noisy's data window; channels are chosen by name (R G B, X Y Z, Z,
/// ...) and converted to float from any pixel type, so multilayer buffers work as they are.
/// Training always uses the full images; `roi` (default: a.noisy's data window) only selects
/// the output region, and pixels of the ROI outside the images are 0. The ROI's channel range
/// is ignored. An uninitialised `dst` is allocated as float covering `roi` (with a.noisy's
/// metadata and display window); an initialised one (>= 3 channels) is written inside `roi`
/// clipped to its data window, its other pixels and channels untouched. `dst` may be one of the
/// inputs; the inputs are otherwise never modified. `nthreads` > 0 overrides options.threads.
///
/// Returns true on success. On failure returns false, leaves `dst` unchanged and records an
/// error on `dst` (`dst.geterror()`) naming the buffer at fault, e.g. "post_correct: b.albedo
/// is 64x64+0+0 but a.noisy is 128x128+0+0", or "post_correct: cancelled" when `progress`
/// returned false.
bool post_correct(OIIO::ImageBuf& dst, const PassBuffers& a, const PassBuffers& b,
                  const sspc::Options& options, sspc::Report* report = nullptr,
                  const sspc::ProgressFn& progress = {}, OIIO::ROI roi = {}, int nthreads = 0);

/// The same correction returning a new float ImageBuf covering `roi`. On failure the returned
/// buffer carries the error: `has_error()` is true and `geterror()` names the buffer at fault.
OIIO::ImageBuf post_correct(const PassBuffers& a, const PassBuffers& b,
                            const sspc::Options& options, sspc::Report* report = nullptr,
                            const sspc::ProgressFn& progress = {}, OIIO::ROI roi = {},
                            int nthreads = 0);

}  // namespace sspc::oiio
