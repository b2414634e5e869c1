// The buffers of both seeds of one view layer, gathered from the seed files and any separate
// files the command line names.
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "command_line.hpp"
#include "sspc/oiio/pass_buffers.hpp"

namespace sspc::cli {

/// The kinds of buffer of one seed, in PassBuffers order.
enum class BufferKind { Noisy, Denoised, Albedo, Normal, Visibility, Depth };
inline constexpr int kBufferKinds = 6;

/// "noisy", "denoised", ... (the names --noisy-a etc. use).
const char* buffer_kind_name(BufferKind kind);

/// The loaded buffers of both halves (0: seed A, 1: seed B) of one view layer.
struct LayerInputs {
    std::string view_layer;
    std::array<std::array<OIIO::ImageBuf, kBufferKinds>, 2> buffers;
    std::array<std::array<std::string, kBufferKinds>, 2> sources;  ///< "" when absent
    std::string noisy_pass_in_base;  ///< seed A's noisy pass when it came from seed file A

    /// Whether buffer `kind` of half `half` was loaded.
    bool has(int half, BufferKind kind) const {
        return !sources[size_t(half)][size_t(kind)].empty();
    }
    /// The PassBuffers of half `half` (pointing into this object).
    oiio::PassBuffers half(int half) const;
};

/// Opens `filename` and checks it can be a seed or reference file: readable, OpenEXR, one
/// part, not deep, a data window of at most `max_pixels` pixels (image_size_limit.hpp).
/// Returns false with `error` naming the file ("x.png: not an OpenEXR file (png)").
bool read_exr_header(const std::string& filename, std::int64_t max_pixels, OIIO::ImageSpec& spec,
                     std::string& error);

/// "b.exr is 64x64+0+0 but a.exr is 128x128+0+0", or "" when the data windows agree.
std::string window_mismatch(const OIIO::ImageSpec& spec, std::string_view name,
                            const OIIO::ImageSpec& base, std::string_view base_name);

/// Loads view layer `view_layer` of both seeds: each buffer from its separate file when the
/// command line names one, else from the seed file (cl.seeds, headers `seed_specs`) by
/// Blender's rules and the pass overrides. Every buffer must match `base`'s data window.
/// Returns false with `error` naming the file and the pass at fault.
bool load_layer_inputs(const CommandLine& cl, const std::array<OIIO::ImageSpec, 2>& seed_specs,
                       std::string_view view_layer, const OIIO::ImageSpec& base,
                       const std::string& base_name, LayerInputs& out, std::string& error);

}  // namespace sspc::cli
