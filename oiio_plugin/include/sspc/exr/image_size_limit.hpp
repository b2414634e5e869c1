// SPDX-License-Identifier: GPL-3.0-or-later
// The largest image sspc agrees to read, checked from a file's header before any pixel buffer
// is allocated: a damaged or hostile header can declare a data window of billions of pixels,
// and allocating buffers for it would abort the process (std::bad_alloc) or get it killed.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "sspc/exr/data_window.hpp"

namespace sspc::exr {

/// The most pixels (width x height of the data window) a file may hold unless the caller
/// raises the limit (the sspc command: --max-pixels): 2^28, a 16384 x 16384 frame. The
/// correction keeps dozens of floats per pixel, so frames this large already need far more
/// memory than a workstation has.
inline constexpr std::int64_t kDefaultMaxPixels = std::int64_t(1) << 28;

/// Why `window` (the data window of `filename`) is too large to read, or "" when it is not: it
/// holds more than `max_pixels` pixels, or reading it at `bytes_per_pixel` bytes per pixel
/// would need more than this machine's physical memory. The message names the file and the
/// window, e.g. "big.exr: the data window 65536x65536+0+0 holds 4294967296 pixels, more than
/// the limit of 268435456 (--max-pixels)".
std::string oversized_image(const DataWindow& window, std::string_view filename,
                            std::int64_t max_pixels, std::uint64_t bytes_per_pixel);

}  // namespace sspc::exr
