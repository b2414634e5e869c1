// SPDX-License-Identifier: GPL-3.0-or-later
// An image in memory as the file route holds it: float planes with their channel names and the
// data window they came from. What a pass, a separate input file or the correction becomes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "sspc/exr/data_window.hpp"
#include "sspc/exr/float_planes.hpp"
#include "sspc/exr/image_size_limit.hpp"

namespace sspc::exr {

/// Float planes (planes.channels == channel_names.size()) with their names and data window.
struct PassImage {
    DataWindow window;
    std::vector<std::string> channel_names;
    FloatPlanes planes;

    /// A pixel plane of channel `c`.
    const float* plane(int c) const { return planes.data.data() + size_t(c) * window.pixels(); }
    float* plane(int c) { return planes.data.data() + size_t(c) * window.pixels(); }
    /// Channels `channels` (indices, repeats allowed) as planes of their own.
    FloatPlanes select(const std::vector<int>& channels) const;
    /// A zero image of `window` with channels `names`.
    static PassImage zeros(const DataWindow& window, std::vector<std::string> names);
};

/// Reads pass `full_pass` of `filename` (from the parts holding it: file_parts.hpp) as float,
/// only that pass's channels, named by their suffixes ("R", "G", "B", "A") and ordered as
/// pass_channels() orders them. A data window of more than `max_pixels` pixels is refused
/// before anything is allocated (image_size_limit.hpp). Returns false with `error` naming the
/// file and the pass. `keep_going` (optional) is asked between blocks of scanlines; when it
/// returns false the read stops and the error says "cancelled".
bool load_pass(const std::string& filename, std::string_view full_pass, std::int64_t max_pixels,
               PassImage& out, std::string& error, const std::function<bool()>& keep_going = {});

/// Reads every channel of every part of the OpenEXR file `filename` as float (a separate input
/// file, e.g. --noisy-a), with the checks of load_pass(). Returns false with `error` naming the
/// file.
bool load_image(const std::string& filename, std::int64_t max_pixels, PassImage& out,
                std::string& error);

}  // namespace sspc::exr
