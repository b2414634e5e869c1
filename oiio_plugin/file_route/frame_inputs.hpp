// SPDX-License-Identifier: GPL-3.0-or-later
// The buffers of both seeds of one view layer, gathered from the seed files and any separate
// files the request names.
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "file_request.hpp"
#include "sspc/oiio/pass_buffers.hpp"

namespace sspc::file_route {

/// The loaded buffers of both halves (0: seed A, 1: seed B) of one view layer.
struct LayerInputs {
    std::string view_layer;
    std::array<std::array<OIIO::ImageBuf, kBufferKinds>, 2> buffers;
    std::array<std::array<std::string, kBufferKinds>, 2> sources;  ///< "" when absent
    std::string noisy_pass_in_base;  ///< seed A's noisy pass when it came from seed file A

    /// Whether buffer `kind` of half `half` was loaded.
    bool has(Half half, BufferKind kind) const { return !source(half, kind).empty(); }
    /// Where buffer `kind` of half `half` came from: "example_A.exr: ViewLayer.Combined".
    const std::string& source(Half half, BufferKind kind) const {
        return sources[size_t(half)][size_t(kind)];
    }
    OIIO::ImageBuf& buffer(Half half, BufferKind kind) {
        return buffers[size_t(half)][size_t(kind)];
    }
    /// The PassBuffers of half `half` (pointing into this object).
    oiio::PassBuffers half(Half half) const;
};

/// Opens `filename` and checks it can be a seed or reference file: readable, OpenEXR, not
/// deep, a data window of at most `max_pixels` pixels (image_size_limit.hpp). `spec` gets the
/// channels of all its parts (exr_parts.hpp). Returns false with `error` naming the file
/// ("x.png: not an OpenEXR file (png)").
bool read_exr_header(const std::string& filename, std::int64_t max_pixels, OIIO::ImageSpec& spec,
                     std::string& error);

/// "b.exr is 64x64+0+0 but a.exr is 128x128+0+0", or "" when the data windows agree.
std::string window_mismatch(const OIIO::ImageSpec& spec, std::string_view name,
                            const OIIO::ImageSpec& base, std::string_view base_name);

/// Loads view layer `view_layer` of both seeds: each buffer the options use from its separate
/// file when the request names one, else from the seed file (request.seeds, headers
/// `seed_specs`) by Blender's rules and the pass overrides. Every buffer must match `base`'s
/// data window. Returns false with `error` naming the file and the pass at fault, or with
/// "cancelled" when `keep_going` (optional, asked before each buffer) returned false.
bool load_layer_inputs(const FileRequest& request, const std::array<OIIO::ImageSpec, 2>& seed_specs,
                       std::string_view view_layer, const OIIO::ImageSpec& base,
                       const std::string& base_name, LayerInputs& out, std::string& error,
                       const std::function<bool()>& keep_going = {});

}  // namespace sspc::file_route
