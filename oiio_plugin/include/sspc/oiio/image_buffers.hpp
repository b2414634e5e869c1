// SPDX-License-Identifier: GPL-3.0-or-later
// OpenImageIO ImageBufs to and from the PassImages of sspc::exr, and Blender passes read
// straight into ImageBufs: the operator's side of what the file route does with OpenEXR.
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "sspc/exr/image_size_limit.hpp"
#include "sspc/exr/pass_image.hpp"

namespace sspc::oiio {

/// `image` as a float ImageBuf: its channels and names, its data window (also the display
/// window); a channel "A" is the alpha channel and a lone "Z" the depth channel.
OIIO::ImageBuf to_image_buf(const exr::PassImage& image);

/// Copies channels `channels` (indices into buf's spec, repeats allowed) of the full data
/// window of `buf` into `out` as float, converting from any pixel type and keeping their
/// names. Returns false and leaves the reason in `error` when the pixels cannot be read (a
/// failed lazy read, a deep image, a volume, a bad index).
bool to_pass_image(const OIIO::ImageBuf& buf, const std::vector<int>& channels, exr::PassImage& out,
                   std::string& error);

/// Pass `full_pass` of the Blender multilayer EXR `filename` as a float ImageBuf (see
/// exr::load_pass: only the pass's channels, named "R", "G", "B", "A"). On error returns a
/// buffer whose has_error() is true, the message naming the file and pass.
OIIO::ImageBuf load_pass(const std::string& filename, std::string_view full_pass,
                         std::int64_t max_pixels = exr::kDefaultMaxPixels,
                         const std::function<bool()>& keep_going = {});

/// Reads subimage 0 of `filename` (any format OIIO reads) with all channels as float; a data
/// window of more than `max_pixels` pixels is refused before anything is allocated.
/// On error returns a buffer whose has_error() is true, the message naming the file.
OIIO::ImageBuf load_image(const std::string& filename,
                          std::int64_t max_pixels = exr::kDefaultMaxPixels);

}  // namespace sspc::oiio
