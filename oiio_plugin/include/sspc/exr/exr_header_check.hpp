// SPDX-License-Identifier: GPL-3.0-or-later
// A check of an OpenEXR file's header, made without OpenEXR before OpenEXR reads the file.
//
// OpenEXR 3.1 allocates by what a header declares before it finds out that the file is too
// short: a string attribute's declared size (up to 2 GB, found by fuzzing: 40 s and 1.7 GB for
// a 5 KB file) and the chunk offset table of the declared data window. So sizes are checked
// against the file's length, and the data window against the pixel limit, first.
#pragma once

#include <cstdint>
#include <string>

namespace sspc::exr {

/// Why the header of the OpenEXR file `filename` cannot be right, or "" when its declared sizes
/// fit in the file and its data window holds at most `max_pixels` pixels (image_size_limit.hpp).
/// Checked: every attribute's size against the bytes left in the file, the data window against
/// `max_pixels`, and the chunk offset table the data window needs against the file's length.
/// Files that are not OpenEXR (no magic number) and unreadable files give "": the image reader
/// reports those. The message names the file, e.g. "a.exr: header attribute 'comments' (string)
/// declares 2147483647 bytes but the file has 4411 bytes left; the file is damaged or
/// truncated".
std::string exr_header_problem(const std::string& filename, std::int64_t max_pixels);

}  // namespace sspc::exr
