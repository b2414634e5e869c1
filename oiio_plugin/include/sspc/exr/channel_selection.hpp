// SPDX-License-Identifier: GPL-3.0-or-later
// Which channels of an image hold a pass, found by their names.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "sspc/buffer_kind.hpp"

namespace sspc::exr {

/// What a buffer holds, which decides the channel names looked for.
enum class ChannelRole {
    Colour,  ///< R G B
    Vector,  ///< X Y Z, else R G B
    Scalar,  ///< one channel: R, else Y, else the only/first one (e.g. visibility)
    Depth,   ///< one channel: Z, else Y, else the only/first one
};

/// The role of each kind of input buffer: Colour for noisy, denoised and albedo, Vector for
/// the normal, Scalar for visibility, Depth for depth.
ChannelRole channel_role(BufferKind kind);

/// What a buffer of `role` needs, for error messages: "R, G, B (or one grey channel)".
std::string_view needed_channels(ChannelRole role);

/// The last component of a channel name: "ViewLayer.Combined.R" -> "R", "G" -> "G".
std::string_view channel_suffix(std::string_view channel_name);

/// Picks the channels (indices into `channels`, an image's channel names) that hold `role`, in
/// order (3 for Colour/Vector, 1 otherwise). Named channels win: the first complete R/G/B (or
/// X/Y/Z) triple sharing one prefix, e.g. "Albedo.R", "Albedo.G", "Albedo.B"; unnamed layouts fall
/// back to the first channels, and a single-channel image serves as grey RGB. Returns an empty
/// vector when the image has too few channels (2 channels for a colour, 0 for anything).
std::vector<int> select_channels(const std::vector<std::string>& channels, ChannelRole role);

/// The alpha channel beside colour channel `colour_channel` (an index into `channels`): the
/// channel named "A" (or "*.A") that shares its prefix. Returns -1 when there is none.
int select_alpha_channel(const std::vector<std::string>& channels, int colour_channel);

/// "R, G, B" for `channels` (for error messages).
std::string channel_list(const std::vector<std::string>& channels);

}  // namespace sspc::exr
