// SPDX-License-Identifier: GPL-3.0-or-later
// The parts of an OpenEXR file seen as one list of channels.
//
// Blender up to 4.5 writes a multilayer EXR as one part holding every pass; Blender 5.0 writes
// one part per pass ("ViewLayer.Combined", "ViewLayer.Noisy Image", ...), each part's channels
// still named in full ("ViewLayer.Combined.R"). Pass lookup works on the channel names alone,
// so a file is read as the channels of all its parts, in part order; each channel remembers
// the part it is in, for reading its pixels and for writing the file back as it was.
#pragma once

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfHeader.h>

#include <cstdint>
#include <string>
#include <vector>

#include "sspc/exr/data_window.hpp"

namespace sspc::exr {

/// Every channel of every part of one file, as three lists indexed alike.
struct FileParts {
    DataWindow window;  ///< the data window every part has
    /// The channels of all parts in part order, each part's in OpenEXR's (name) order.
    std::vector<std::string> channel_names;
    std::vector<Imf::Channel> channels;  ///< their pixel types (and OpenEXR's other fields)
    std::vector<int> part_of;            ///< the part holding each
    /// Each part's own header (its channels, its name, its attributes), in file order.
    std::vector<Imf::Header> parts;
};

/// Reads the headers of every part of the OpenEXR file `filename` into `out`. Returns false
/// with `error` naming the file (and the part) for an empty, damaged (exr_header_check.hpp)
/// or unreadable file, one that is not OpenEXR, deep parts, subsampled channels, parts whose
/// data window differs from part 0's, a channel name found in two parts, and a data window of
/// more than `max_pixels` pixels (image_size_limit.hpp).
bool read_file_parts(const std::string& filename, std::int64_t max_pixels, FileParts& out,
                     std::string& error);

/// The bytes of one sample of `type` (2 for HALF, 4 for FLOAT and UINT).
size_t sample_size(Imf::PixelType type);

}  // namespace sspc::exr
