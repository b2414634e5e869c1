// SPDX-License-Identifier: GPL-3.0-or-later
// The passes of Blender multilayer EXR files: naming, the choice of each buffer, and loading.
//
// Blender (OPEN_EXR_MULTILAYER) names channels "<ViewLayer>.<Pass>.<R|G|B|A|X|Y|Z>", e.g.
// "ViewLayer.Denoising Albedo.R"; the compositor's output is the layer "Composite".
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "sspc/buffer_kind.hpp"
#include "sspc/oiio/image_size_limit.hpp"

namespace sspc::oiio {

/// The layer Blender's compositor writes its result to; not a view layer.
inline constexpr std::string_view kCompositeLayer = "Composite";

/// A channel name split Blender's way, from the right: "View.Layer.Combined.R" is layer
/// "View.Layer", pass "Combined", channel "R". Missing parts are empty ("R": channel only).
struct ChannelNameParts {
    std::string layer;
    std::string pass;
    std::string channel;
    /// "<layer>.<pass>" (or whichever part is non-empty): the name every channel of a pass shares.
    std::string full_pass() const;
};

/// Splits an OIIO channel name into layer, pass and channel (see ChannelNameParts).
ChannelNameParts split_channel_name(std::string_view channel_name);

/// The view layers of `spec` in order of first appearance, "Composite" left out.
/// Returns an empty list for a file without layered channel names.
std::vector<std::string> view_layers(const OIIO::ImageSpec& spec);

/// Every pass of `spec` ("ViewLayer.Combined", "Composite.Combined", ...) in order of first
/// appearance; "" stands for unlayered channels such as plain "R", "G", "B".
std::vector<std::string> pass_names(const OIIO::ImageSpec& spec);

/// The channel indices of pass `full_pass` in `spec`, ordered R G B A, then X Y Z W, then the
/// rest in file order. Returns an empty list when the file has no such pass.
std::vector<int> pass_channels(const OIIO::ImageSpec& spec, std::string_view full_pass);

/// What the user asked for; empty names mean "by Blender's rules".
struct PassRequest {
    std::string noisy_pass;       ///< "Noisy Image", or a full name "Other.Combined"
    std::string denoised_pass;    ///< e.g. "Composite.Combined"
    std::string visibility_pass;  ///< e.g. "AO"; the visibility kind needs one
    /// The kinds to resolve (one taken from elsewhere, e.g. a separate file, is not); a wanted
    /// feature pass is required. Default: noisy, denoised, albedo, normal.
    std::array<bool, kBufferKinds> wanted = {true, true, true, true, false, false};
};

/// The full pass names chosen for one view layer of one file, by kind; "" when not used.
struct ResolvedPasses {
    std::string view_layer;
    std::array<std::string, kBufferKinds> pass;

    const std::string& operator[](BufferKind kind) const { return pass[size_t(kind)]; }
};

/// Chooses the passes of view layer `view_layer` in `spec` (read from `filename`):
/// noisy = "<VL>.Noisy Image" when present, else "<VL>.Combined"; denoised = "<VL>.Combined"
/// when "Noisy Image" is present, else "Composite.Combined"; features "<VL>.Denoising Albedo",
/// "<VL>.Denoising Normal", "<VL>.Denoising Depth" and "<VL>.<visibility_pass>" as wanted.
/// A requested name is looked up as "<VL>.<name>" first, then as a full pass name.
/// Returns false and sets `error` naming the file and the pass, e.g. "seed_a.exr: no pass
/// 'ViewLayer.Denoising Albedo' (have: ViewLayer.Combined, ...)".
bool resolve_passes(const OIIO::ImageSpec& spec, std::string_view filename,
                    std::string_view view_layer, const PassRequest& request, ResolvedPasses& out,
                    std::string& error);

/// Reads pass `full_pass` of `filename` (from the part holding it: exr_parts.hpp) as a float
/// ImageBuf holding only that pass's channels (named by their suffixes "R", "G", "B", "A",
/// ordered as pass_channels()), with the file's data window. Only the pass's channel range is
/// read (OIIO ImageInput).
/// A data window of more than `max_pixels` pixels is refused before anything is allocated
/// (image_size_limit.hpp). On error returns a buffer whose has_error() is true, the message
/// naming the file and pass. `keep_going` (optional) is asked between blocks of scanlines;
/// when it returns false the read stops and the error says "cancelled".
OIIO::ImageBuf load_pass(const std::string& filename, std::string_view full_pass,
                         std::int64_t max_pixels = kDefaultMaxPixels,
                         const std::function<bool()>& keep_going = {});

/// Reads subimage 0 of `filename` (any format OIIO reads) with all channels as float; a data
/// window of more than `max_pixels` pixels is refused before anything is allocated.
/// On error returns a buffer whose has_error() is true, the message naming the file.
OIIO::ImageBuf load_image(const std::string& filename, std::int64_t max_pixels = kDefaultMaxPixels);

}  // namespace sspc::oiio
