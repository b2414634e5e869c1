// SPDX-License-Identifier: GPL-3.0-or-later
// Every channel of an OpenEXR file kept bit for bit in its own pixel type, so that a file can
// be rewritten with channels added and nothing else changed.
#pragma once

#include <OpenEXR/ImfPixelType.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "checked_output_proxy.hpp"
#include "sspc/exr/file_parts.hpp"

namespace sspc::file_route {

/// Every channel of a file: the channels and headers of all its parts (file_parts.hpp) and one
/// plane of raw samples per channel. Part 0's header carries the attributes the caller adds.
struct NativeImage {
    exr::FileParts file;
    std::vector<std::vector<std::byte>> planes;

    /// Pixels per plane.
    size_t pixel_count() const { return file.window.pixels(); }
    /// The index of channel `name`, or -1.
    int find_channel(std::string_view name) const;
    /// The pixel type of channel `c`.
    Imf::PixelType channel_type(int c) const { return file.channels[size_t(c)].type; }
    /// Adds channel `name` (or replaces it, keeping its position) holding `values` (one float
    /// per pixel, row by row) converted to `type`. Returns the channel's index.
    int set_channel(const std::string& name, Imf::PixelType type, const float* values);
    /// Adds channel `name` (or replaces it) as a bit-exact copy of channel `from` with its
    /// type. Returns the new channel's index.
    int copy_channel(int from, const std::string& name);
    /// Adds channel `name` (or replaces it, keeping its position) holding `plane`, samples of
    /// `type`. Returns the channel's index. In a file of several parts a new channel goes to
    /// the part holding its pass ("<layer>.<pass>"), or to a new part named after it.
    int put_channel(const std::string& name, Imf::PixelType type, std::vector<std::byte> plane);

  private:
    // The part a new channel `name` goes to (see put_channel); adds that part if it is new.
    int part_for(const std::string& name);
};

/// Reads every part of `filename` without any conversion. Returns false with `error` naming
/// the file ("a.exr: cannot read pixels: ...") for unreadable or deep files, parts of other
/// sizes, and data windows of more than `max_pixels` pixels (refused before anything is
/// allocated). `keep_going` (optional) is asked between blocks of scanlines; when it returns
/// false the read stops and `error` says "cancelled".
bool read_native_image(const std::string& filename, std::int64_t max_pixels, NativeImage& out,
                       std::string& error, const std::function<bool()>& keep_going = {});

/// Writes `image` as OpenEXR, part by part, through `file`, whatever its name's extension;
/// tiled parts are written as scanlines. Returns false with `error` naming the file on
/// failure, including a failed write only `file` saw. `keep_going` (optional) is asked before
/// the write and between blocks of scanlines; when it returns false the write stops and
/// `error` is "cancelled" (what was written is incomplete: the caller drops it).
bool write_native_image(CheckedOutputProxy& file, const NativeImage& image, std::string& error,
                        const std::function<bool()>& keep_going = {});

}  // namespace sspc::file_route
