// SPDX-License-Identifier: GPL-3.0-or-later
// The buffers of both seeds of one view layer, gathered from the seed files and any separate
// files the request names.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "file_request.hpp"
#include "sspc/exr/file_parts.hpp"
#include "sspc/exr/pass_correction.hpp"
#include "sspc/exr/pass_image.hpp"

namespace sspc::file_route {

/// The loaded buffers of both halves (0: seed A, 1: seed B) of one view layer.
struct LayerInputs {
    std::string view_layer;
    std::array<std::array<exr::PassImage, kBufferKinds>, 2> buffers;
    std::array<std::array<std::string, kBufferKinds>, 2> sources;  ///< "" when absent
    std::string noisy_pass_in_base;  ///< seed A's noisy pass when it came from seed file A
    /// Seed A's motion pass (Blender's Vector pass) for options.temporal_history, and where it
    /// came from ("" when the seed files have none).
    exr::PassImage motion;
    std::string motion_source;

    /// Whether buffer `kind` of half `half` was loaded.
    bool has(Half half, BufferKind kind) const { return !source(half, kind).empty(); }
    /// Where buffer `kind` of half `half` came from: "example_A.exr: ViewLayer.Combined".
    const std::string& source(Half half, BufferKind kind) const {
        return sources[size_t(half)][size_t(kind)];
    }
    exr::PassImage& buffer(Half half, BufferKind kind) {
        return buffers[size_t(half)][size_t(kind)];
    }
    const exr::PassImage& buffer(Half half, BufferKind kind) const {
        return buffers[size_t(half)][size_t(kind)];
    }
    /// The PassImages of half `half` (pointing into this object).
    exr::PassImages half(Half half) const;
};

/// Loads view layer `view_layer` of both seeds: each buffer the options use from its separate
/// file when the request names one, else from the seed file (request.seeds, headers
/// `seeds`) by Blender's rules and the pass overrides. Every buffer must match `base`, the
/// data window of `base_name`. With options.temporal_history and a Vector pass in the seed
/// files, that pass (seed A's) and the depth of both seeds are read too, depth even when
/// use_depth is off (the history needs it). Returns false with `error` naming the file and
/// the pass at fault, or with "cancelled" when `keep_going` (optional, asked before each
/// buffer) returned false.
bool load_layer_inputs(const FileRequest& request, const std::array<exr::FileParts, 2>& seeds,
                       std::string_view view_layer, const exr::DataWindow& base,
                       const std::string& base_name, LayerInputs& out, std::string& error,
                       const std::function<bool()>& keep_going = {});

}  // namespace sspc::file_route
