// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/exr/blender_passes.hpp"

#include <algorithm>
#include <utility>

namespace sspc::exr {

namespace {

// Position of a channel suffix in the order passes are handed out.
int canonical_rank(std::string_view suffix) {
    static const std::string_view kOrder[] = {"R", "G", "B", "A", "X", "Y", "Z", "W"};
    for (size_t i = 0; i < std::size(kOrder); ++i)
        if (suffix == kOrder[i]) return int(i);
    return int(std::size(kOrder));
}

bool has_pass(const std::vector<std::string>& channels, std::string_view full_pass) {
    return !pass_channels(channels, full_pass).empty();
}

std::string join_passes(const std::vector<std::string>& channels) {
    std::string s;
    for (const std::string& p : pass_names(channels))
        s += (s.empty() ? "" : ", ") + (p.empty() ? "(unlayered)" : p);
    return s.empty() ? "no channels" : s;
}

std::string in_layer(std::string_view layer, std::string_view pass) {
    return std::string(layer) + "." + std::string(pass);
}

std::string missing_pass(std::string_view filename, std::string_view pass,
                         const std::vector<std::string>& channels, std::string_view hint = {}) {
    return std::string(filename) + ": no pass '" + std::string(pass) + "'" +
           (hint.empty() ? "" : " for " + std::string(hint)) + " (have: " + join_passes(channels) +
           ")";
}

// A user-given pass name: "<VL>.<name>" when the file has it, else the name as a full pass.
bool lookup_requested(const std::vector<std::string>& channels, std::string_view filename,
                      std::string_view layer, const std::string& name, const char* option,
                      std::string& out, std::string& error) {
    const std::string relative = in_layer(layer, name);
    if (has_pass(channels, relative)) {
        out = relative;
        return true;
    }
    if (has_pass(channels, name)) {
        out = name;
        return true;
    }
    error = std::string(filename) + ": no pass '" + relative + "' or '" + name + "' for " + option +
            " (have: " + join_passes(channels) + ")";
    return false;
}

// Blender names its ambient occlusion pass "AO" up to 4.5 and "Ambient Occlusion" from 5.0:
// either name asks for the one the file has.
std::string blender_pass_name(const std::vector<std::string>& channels, std::string_view layer,
                              const std::string& name) {
    static const std::string kAmbientOcclusion[] = {"AO", "Ambient Occlusion"};
    for (int i = 0; i < 2; ++i)
        if (name == kAmbientOcclusion[i] && !has_pass(channels, in_layer(layer, name)) &&
            has_pass(channels, in_layer(layer, kAmbientOcclusion[1 - i])))
            return kAmbientOcclusion[1 - i];
    return name;
}

}  // namespace

std::string ChannelNameParts::full_pass() const {
    if (layer.empty()) return pass;
    if (pass.empty()) return layer;
    return layer + "." + pass;
}

ChannelNameParts split_channel_name(std::string_view name) {
    ChannelNameParts parts;
    const size_t last = name.rfind('.');
    if (last == std::string_view::npos) {
        parts.channel = std::string(name);
        return parts;
    }
    parts.channel = std::string(name.substr(last + 1));
    const std::string_view rest = name.substr(0, last);
    const size_t second = rest.rfind('.');
    if (second == std::string_view::npos) {
        parts.pass = std::string(rest);
    } else {
        parts.layer = std::string(rest.substr(0, second));
        parts.pass = std::string(rest.substr(second + 1));
    }
    return parts;
}

std::vector<std::string> view_layers(const std::vector<std::string>& channels) {
    std::vector<std::string> layers;
    for (const std::string& channel : channels) {
        const ChannelNameParts parts = split_channel_name(channel);
        if (parts.layer.empty() || parts.layer == kCompositeLayer) continue;
        if (std::find(layers.begin(), layers.end(), parts.layer) == layers.end())
            layers.push_back(parts.layer);
    }
    return layers;
}

std::vector<std::string> pass_names(const std::vector<std::string>& channels) {
    std::vector<std::string> passes;
    for (const std::string& channel : channels) {
        const std::string pass = split_channel_name(channel).full_pass();
        if (std::find(passes.begin(), passes.end(), pass) == passes.end()) passes.push_back(pass);
    }
    return passes;
}

std::vector<int> pass_channels(const std::vector<std::string>& channels,
                               std::string_view full_pass) {
    std::vector<int> found;
    for (size_t i = 0; i < channels.size(); ++i)
        if (split_channel_name(channels[i]).full_pass() == full_pass) found.push_back(int(i));
    std::stable_sort(found.begin(), found.end(), [&](int l, int r) {
        return canonical_rank(split_channel_name(channels[size_t(l)]).channel) <
               canonical_rank(split_channel_name(channels[size_t(r)]).channel);
    });
    return found;
}

namespace {

// A pass name the user gave, with the option that gave it.
struct Requested {
    const std::string& name;
    const char* option;
};
// Blender's choice of pass, with what it is for error messages.
struct Default {
    std::string name;
    std::string what;
};

// The noisy or the denoised pass: the user's name looked up when given, else Blender's
// default, which must exist.
bool resolve_image(const std::vector<std::string>& channels, std::string_view filename,
                   std::string_view view_layer, const Requested& requested, const Default& fallback,
                   std::string& out, std::string& error) {
    if (!requested.name.empty())
        return lookup_requested(channels, filename, view_layer, requested.name, requested.option,
                                out, error);
    out = fallback.name;
    if (has_pass(channels, out)) return true;
    error = missing_pass(filename, out, channels, fallback.what);
    return false;
}

}  // namespace

bool resolve_passes(const std::vector<std::string>& channels, std::string_view filename,
                    std::string_view view_layer, const PassRequest& request, ResolvedPasses& out,
                    std::string& error) {
    const std::vector<std::string> layers = view_layers(channels);
    if (std::find(layers.begin(), layers.end(), view_layer) == layers.end()) {
        std::string have;
        for (const std::string& l : layers) have += (have.empty() ? "" : ", ") + l;
        error = std::string(filename) + ": no view layer '" + std::string(view_layer) +
                "' (have: " + (have.empty() ? "none; not a Blender multilayer file" : have) + ")";
        return false;
    }
    ResolvedPasses r;
    r.view_layer = std::string(view_layer);
    const std::string noisy_image = in_layer(view_layer, "Noisy Image");
    const std::string combined = in_layer(view_layer, "Combined");
    const bool denoised_by_cycles = has_pass(channels, noisy_image);
    auto wanted = [&](BufferKind k) { return request.wanted[size_t(k)]; };
    auto pass = [&](BufferKind k) -> std::string& { return r.pass[size_t(k)]; };

    if (wanted(BufferKind::Noisy) &&
        !resolve_image(channels, filename, view_layer, {request.noisy_pass, "--noisy-pass"},
                       {denoised_by_cycles ? noisy_image : combined, "the noisy image"},
                       pass(BufferKind::Noisy), error))
        return false;
    const std::string denoised_what = denoised_by_cycles
                                          ? "the denoised image"
                                          : "the denoised image, as there is no '" + noisy_image +
                                                "'; name one with --denoised-pass";
    if (wanted(BufferKind::Denoised) &&
        !resolve_image(
            channels, filename, view_layer, {request.denoised_pass, "--denoised-pass"},
            {denoised_by_cycles ? combined : in_layer(kCompositeLayer, "Combined"), denoised_what},
            pass(BufferKind::Denoised), error))
        return false;
    // Blender's Denoising Data passes: required when wanted.
    for (auto [kind, name] : {std::pair{BufferKind::Albedo, "Denoising Albedo"},
                              std::pair{BufferKind::Normal, "Denoising Normal"},
                              std::pair{BufferKind::Depth, "Denoising Depth"}}) {
        if (!wanted(kind)) continue;
        const std::string full = in_layer(view_layer, name);
        if (!has_pass(channels, full)) {
            const std::string what(buffer_kind_name(kind));
            error = missing_pass(filename, full, channels) +
                    "; render with the view layer's Denoising Data passes, or leave the " + what +
                    " out (use_" + what + " off: --no-use-" + what + ")";
            return false;
        }
        pass(kind) = full;
    }
    if (wanted(BufferKind::Visibility) && !request.visibility_pass.empty() &&
        !lookup_requested(channels, filename, view_layer,
                          blender_pass_name(channels, view_layer, request.visibility_pass),
                          "--visibility-pass", pass(BufferKind::Visibility), error))
        return false;
    out = std::move(r);
    return true;
}

}  // namespace sspc::exr
