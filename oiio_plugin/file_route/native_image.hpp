// SPDX-License-Identifier: GPL-3.0-or-later
// Every channel of an image file kept bit for bit in its own pixel format, so that a file can
// be rewritten with channels added and nothing else changed.
#pragma once

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace sspc::file_route {

/// Every channel of a file: the channels of all its parts (exr_parts.hpp) in one spec
/// (channelformats filled for every channel; part 0's attributes), one plane of raw samples
/// per channel, and the part each channel is written to.
struct NativeImage {
    OIIO::ImageSpec spec;
    std::vector<std::vector<std::byte>> planes;
    /// The file's parts (their headers; channel lists are rebuilt from `part_of` on writing)
    /// and, per channel, the part it belongs to. One part: a file written in one part.
    std::vector<OIIO::ImageSpec> parts;
    std::vector<int> part_of;

    /// Pixels per plane.
    size_t pixel_count() const;
    /// The index of channel `name`, or -1.
    int find_channel(std::string_view name) const;
    /// The pixel format of channel `c`.
    OIIO::TypeDesc channel_format(int c) const;
    /// Adds channel `name` (or replaces it, keeping its position) holding `values` (one float
    /// per pixel, row by row) converted to `format`. Returns the channel's index.
    int set_channel(const std::string& name, OIIO::TypeDesc format, const float* values);
    /// Adds channel `name` (or replaces it) as a bit-exact copy of channel `from` with its
    /// format. Returns the new channel's index.
    int copy_channel(int from, const std::string& name);
    /// Adds channel `name` (or replaces it, keeping its position) holding `plane`, samples of
    /// `format`. Returns the channel's index. In a file of several parts a new channel goes
    /// to the part holding its pass ("<layer>.<pass>"), or to a new part named after it.
    int put_channel(const std::string& name, OIIO::TypeDesc format, std::vector<std::byte> plane);

  private:
    // The part a new channel `name` goes to (see put_channel); adds that part if it is new.
    int part_for(const std::string& name);
};

/// Reads every part of `filename` without any conversion. Returns false with `error` naming
/// the file ("a.exr: cannot read pixels: ...") for unreadable or deep files, parts of other
/// sizes, and data windows of more than `max_pixels` pixels (refused before anything is
/// allocated).
/// `keep_going` (optional) is asked between blocks of scanlines; when it returns false the
/// read stops and `error` says "cancelled".
bool read_native_image(const std::string& filename, std::int64_t max_pixels, NativeImage& out,
                       std::string& error, const std::function<bool()>& keep_going = {});

/// Writes `image`, part by part, through `file` (named `filename`; e.g. a CheckedOutputProxy)
/// with the OIIO writer `format_name` (e.g. "openexr"), whatever the file name's extension.
/// Returns false with `error` naming the file on failure, including a failed write the writer
/// itself missed (an error recorded on `file`). `keep_going` (optional) is asked before the write
/// and between blocks of scanlines; when it returns false the write stops and `error` is
/// "cancelled" (what was written is incomplete: the caller drops it).
bool write_native_image(OIIO::Filesystem::IOProxy& file, const std::string& filename,
                        const std::string& format_name, const NativeImage& image,
                        std::string& error, const std::function<bool()>& keep_going = {});

}  // namespace sspc::file_route
