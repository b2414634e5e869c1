// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/exr/channel_selection.hpp"

#include <array>

namespace sspc::exr {

namespace {

std::string_view channel_prefix(std::string_view name) {
    const size_t dot = name.rfind('.');
    return dot == std::string_view::npos ? std::string_view() : name.substr(0, dot + 1);
}

// The first triple of channels named prefix+n0, prefix+n1, prefix+n2 with one shared prefix.
std::vector<int> named_triple(const std::vector<std::string>& channels,
                              const std::array<const char*, 3>& n) {
    const int count = int(channels.size());
    for (int i = 0; i < count; ++i) {
        const std::string& first = channels[size_t(i)];
        if (channel_suffix(first) != n[0]) continue;
        const std::string_view prefix = channel_prefix(first);
        std::vector<int> found = {i};
        for (int k = 1; k < 3; ++k)
            for (int j = 0; j < count; ++j) {
                const std::string& other = channels[size_t(j)];
                if (channel_prefix(other) == prefix && channel_suffix(other) == n[size_t(k)]) {
                    found.push_back(j);
                    break;
                }
            }
        if (found.size() == 3) return found;
    }
    return {};
}

int named_single(const std::vector<std::string>& channels, std::string_view suffix) {
    for (size_t i = 0; i < channels.size(); ++i)
        if (channel_suffix(channels[i]) == suffix) return int(i);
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

std::vector<int> select_channels(const std::vector<std::string>& channels, ChannelRole role) {
    const int count = int(channels.size());
    if (count == 0) return {};
    switch (role) {
        case ChannelRole::Colour:
        case ChannelRole::Vector: {
            if (role == ChannelRole::Vector)
                if (auto xyz = named_triple(channels, {"X", "Y", "Z"}); !xyz.empty()) return xyz;
            if (auto rgb = named_triple(channels, {"R", "G", "B"}); !rgb.empty()) return rgb;
            if (count >= 3) return {0, 1, 2};
            if (count == 1) return {0, 0, 0};  // grey
            return {};
        }
        case ChannelRole::Scalar:
        case ChannelRole::Depth: {
            const char* preferred = role == ChannelRole::Depth ? "Z" : "R";
            for (const char* name : {preferred, "Y"})
                if (int c = named_single(channels, name); c >= 0) return {c};
            return {0};
        }
    }
    return {};
}

int select_alpha_channel(const std::vector<std::string>& channels, int colour_channel) {
    if (colour_channel < 0 || colour_channel >= int(channels.size())) return -1;
    const std::string_view prefix = channel_prefix(channels[size_t(colour_channel)]);
    for (size_t i = 0; i < channels.size(); ++i)
        if (channel_prefix(channels[i]) == prefix && channel_suffix(channels[i]) == "A")
            return int(i);
    return -1;
}

std::string channel_list(const std::vector<std::string>& channels) {
    std::string s;
    for (size_t i = 0; i < channels.size(); ++i) s += (i ? ", " : "") + channels[i];
    return s.empty() ? "no channels" : s;
}

}  // namespace sspc::exr
