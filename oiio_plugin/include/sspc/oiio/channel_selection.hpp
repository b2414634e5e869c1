// SPDX-License-Identifier: GPL-3.0-or-later
// Which channels of an ImageBuf hold a pass, found by OIIO channel names.
#pragma once

#include <OpenImageIO/imageio.h>

#include <string>
#include <string_view>
#include <vector>

#include "sspc/buffer_kind.hpp"

namespace sspc::oiio {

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

/// The last component of an OIIO channel name: "ViewLayer.Combined.R" -> "R", "G" -> "G".
std::string_view channel_suffix(std::string_view channel_name);

/// Picks the channels of `spec` that hold `role`, in order (3 for Colour/Vector, 1 otherwise).
/// Named channels win: the first complete R/G/B (or X/Y/Z) triple sharing one prefix, e.g.
/// "Albedo.R", "Albedo.G", "Albedo.B"; unnamed layouts fall back to the first channels, and a
/// single-channel image serves as grey RGB. Returns an empty vector when the image has too few
/// channels (2 channels for a colour, 0 for anything).
std::vector<int> select_channels(const OIIO::ImageSpec& spec, ChannelRole role);

/// The alpha channel of `spec`: spec.alpha_channel, else a channel named "A" (or "*.A") that
/// shares the prefix of channel `colour_channel` when given. Returns -1 when there is none.
int select_alpha_channel(const OIIO::ImageSpec& spec, int colour_channel = -1);

/// "R, G, B" for the channels of `spec` (for error messages).
std::string channel_list(const OIIO::ImageSpec& spec);

}  // namespace sspc::oiio
