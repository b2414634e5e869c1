// SPDX-License-Identifier: GPL-3.0-or-later
// The parts of an image file seen as one list of channels.
//
// Blender up to 4.5 writes a multilayer EXR as one part holding every pass; Blender 5.0 writes
// one part per pass ("ViewLayer.Combined", "ViewLayer.Noisy Image", ...), each part's channels
// still named in full ("ViewLayer.Combined.R"). Pass lookup works on the channel names alone,
// so a file is read as the channels of all its parts, in part order; each channel remembers
// the part it is in, for reading its pixels and for writing the file back as it was.
#pragma once

#include <OpenImageIO/imageio.h>

#include <string>
#include <vector>

namespace sspc::oiio {

/// Every channel of every part of one file.
struct FileParts {
    /// Part 0's header with the channels of all parts (names and formats, in part order).
    OIIO::ImageSpec spec;
    /// Each part's own header (its channels, its name, its attributes), in file order.
    std::vector<OIIO::ImageSpec> parts;
    /// For channel c of `spec`: the part holding it and its index within that part.
    std::vector<int> part_of;
    std::vector<int> index_in_part;

    bool multi_part() const { return parts.size() > 1; }
};

/// Reads the headers of every part of the file `in` (named `filename`) into `out`. Returns
/// false with `error` naming the file (and the part) for deep parts, parts whose data window
/// differs from part 0's and a channel name found in two parts. Leaves `in` on any part.
bool read_file_parts(OIIO::ImageInput& in, const std::string& filename, FileParts& out,
                     std::string& error);

}  // namespace sspc::oiio
