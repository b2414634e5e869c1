// SPDX-License-Identifier: GPL-3.0-or-later
// The passes of Blender multilayer EXR files: naming and the choice of each buffer.
//
// Blender (OPEN_EXR_MULTILAYER) names channels "<ViewLayer>.<Pass>.<R|G|B|A|X|Y|Z>", e.g.
// "ViewLayer.Denoising Albedo.R"; the compositor's output is the layer "Composite".
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "sspc/buffer_kind.hpp"

namespace sspc::exr {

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

/// Splits a channel name into layer, pass and channel (see ChannelNameParts).
ChannelNameParts split_channel_name(std::string_view channel_name);

/// The view layers among `channels` (a file's channel names) in order of first appearance,
/// "Composite" left out. Returns an empty list for a file without layered channel names.
std::vector<std::string> view_layers(const std::vector<std::string>& channels);

/// Every pass among `channels` ("ViewLayer.Combined", "Composite.Combined", ...) in order of first
/// appearance; "" stands for unlayered channels such as plain "R", "G", "B".
std::vector<std::string> pass_names(const std::vector<std::string>& channels);

/// The indices into `channels` of pass `full_pass`, ordered R G B A, then X Y Z W, then the
/// rest in file order. Returns an empty list when the file has no such pass.
std::vector<int> pass_channels(const std::vector<std::string>& channels,
                               std::string_view full_pass);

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

/// Chooses the passes of view layer `view_layer` among `channels` (those of `filename`):
/// noisy = "<VL>.Noisy Image" when present, else "<VL>.Combined"; denoised = "<VL>.Combined"
/// when "Noisy Image" is present, else "Composite.Combined"; features "<VL>.Denoising Albedo",
/// "<VL>.Denoising Normal", "<VL>.Denoising Depth" and "<VL>.<visibility_pass>" as wanted.
/// A requested name is looked up as "<VL>.<name>" first, then as a full pass name.
/// Returns false and sets `error` naming the file and the pass, e.g. "seed_a.exr: no pass
/// 'ViewLayer.Denoising Albedo' (have: ViewLayer.Combined, ...)".
bool resolve_passes(const std::vector<std::string>& channels, std::string_view filename,
                    std::string_view view_layer, const PassRequest& request, ResolvedPasses& out,
                    std::string& error);

}  // namespace sspc::exr
