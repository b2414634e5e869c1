// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/oiio/channel_selection.hpp"

#include <array>

namespace sspc::oiio {

namespace {

std::string_view channel_prefix(std::string_view name) {
    const size_t dot = name.rfind('.');
    return dot == std::string_view::npos ? std::string_view() : name.substr(0, dot + 1);
}

// The first triple of channels named prefix+n0, prefix+n1, prefix+n2 with one shared prefix.
std::vector<int> named_triple(const OIIO::ImageSpec& spec, const std::array<const char*, 3>& n) {
    for (int i = 0; i < spec.nchannels; ++i) {
        const std::string& first = spec.channelnames[size_t(i)];
        if (channel_suffix(first) != n[0]) continue;
        const std::string_view prefix = channel_prefix(first);
        std::vector<int> found = {i};
        for (int k = 1; k < 3; ++k)
            for (int j = 0; j < spec.nchannels; ++j) {
                const std::string& other = spec.channelnames[size_t(j)];
                if (channel_prefix(other) == prefix && channel_suffix(other) == n[size_t(k)]) {
                    found.push_back(j);
                    break;
                }
            }
        if (found.size() == 3) return found;
    }
    return {};
}

int named_single(const OIIO::ImageSpec& spec, std::string_view suffix) {
    for (int i = 0; i < spec.nchannels; ++i)
        if (channel_suffix(spec.channelnames[size_t(i)]) == suffix) return i;
    return -1;
}

}  // namespace

ChannelRole channel_role(BufferKind kind) {
    switch (kind) {
        case BufferKind::Normal:
            return ChannelRole::Vector;
        case BufferKind::Visibility:
            return ChannelRole::Scalar;
        case BufferKind::Depth:
            return ChannelRole::Depth;
        default:
            return ChannelRole::Colour;
    }
}

std::string_view needed_channels(ChannelRole role) {
    switch (role) {
        case ChannelRole::Colour:
            return "R, G, B (or one grey channel)";
        case ChannelRole::Vector:
            return "X, Y, Z (or R, G, B)";
        default:
            return "at least one channel";
    }
}

std::string_view channel_suffix(std::string_view name) {
    const size_t dot = name.rfind('.');
    return dot == std::string_view::npos ? name : name.substr(dot + 1);
}

std::vector<int> select_channels(const OIIO::ImageSpec& spec, ChannelRole role) {
    if (spec.nchannels <= 0) return {};
    switch (role) {
        case ChannelRole::Colour:
        case ChannelRole::Vector: {
            if (role == ChannelRole::Vector)
                if (auto xyz = named_triple(spec, {"X", "Y", "Z"}); !xyz.empty()) return xyz;
            if (auto rgb = named_triple(spec, {"R", "G", "B"}); !rgb.empty()) return rgb;
            if (spec.nchannels >= 3) return {0, 1, 2};
            if (spec.nchannels == 1) return {0, 0, 0};  // grey
            return {};
        }
        case ChannelRole::Scalar:
        case ChannelRole::Depth: {
            const char* preferred = role == ChannelRole::Depth ? "Z" : "R";
            for (const char* name : {preferred, "Y"})
                if (int c = named_single(spec, name); c >= 0) return {c};
            return {0};
        }
    }
    return {};
}

int select_alpha_channel(const OIIO::ImageSpec& spec, int colour_channel) {
    if (colour_channel >= 0 && colour_channel < spec.nchannels) {
        const std::string_view prefix = channel_prefix(spec.channelnames[size_t(colour_channel)]);
        for (int i = 0; i < spec.nchannels; ++i) {
            const std::string& name = spec.channelnames[size_t(i)];
            if (channel_prefix(name) == prefix && channel_suffix(name) == "A") return i;
        }
        return -1;
    }
    if (spec.alpha_channel >= 0 && spec.alpha_channel < spec.nchannels) return spec.alpha_channel;
    return named_single(spec, "A");
}

std::string channel_list(const OIIO::ImageSpec& spec) {
    std::string s;
    for (int i = 0; i < spec.nchannels; ++i) s += (i ? ", " : "") + spec.channelnames[size_t(i)];
    return s.empty() ? "no channels" : s;
}

}  // namespace sspc::oiio
