// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/oiio/blender_passes.hpp"

#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <new>
#include <utility>

#include "sspc/oiio/exr_header_check.hpp"
#include "sspc/oiio/exr_parts.hpp"
#include "sspc/oiio/stop_asker.hpp"

namespace sspc::oiio {

namespace {

// Position of a channel suffix in the order passes are handed out.
int canonical_rank(std::string_view suffix) {
    static const std::string_view kOrder[] = {"R", "G", "B", "A", "X", "Y", "Z", "W"};
    for (size_t i = 0; i < std::size(kOrder); ++i)
        if (suffix == kOrder[i]) return int(i);
    return int(std::size(kOrder));
}

bool has_pass(const OIIO::ImageSpec& spec, std::string_view full_pass) {
    return !pass_channels(spec, full_pass).empty();
}

std::string join_passes(const OIIO::ImageSpec& spec) {
    std::string s;
    for (const std::string& p : pass_names(spec))
        s += (s.empty() ? "" : ", ") + (p.empty() ? "(unlayered)" : p);
    return s.empty() ? "no channels" : s;
}

std::string in_layer(std::string_view layer, std::string_view pass) {
    return std::string(layer) + "." + std::string(pass);
}

std::string missing_pass(std::string_view filename, std::string_view pass,
                         const OIIO::ImageSpec& spec, std::string_view hint = {}) {
    return std::string(filename) + ": no pass '" + std::string(pass) + "'" +
           (hint.empty() ? "" : " for " + std::string(hint)) + " (have: " + join_passes(spec) + ")";
}

// A user-given pass name: "<VL>.<name>" when the file has it, else the name as a full pass.
bool lookup_requested(const OIIO::ImageSpec& spec, std::string_view filename,
                      std::string_view layer, const std::string& name, const char* option,
                      std::string& out, std::string& error) {
    const std::string relative = in_layer(layer, name);
    if (has_pass(spec, relative)) {
        out = relative;
        return true;
    }
    if (has_pass(spec, name)) {
        out = name;
        return true;
    }
    error = std::string(filename) + ": no pass '" + relative + "' or '" + name + "' for " + option +
            " (have: " + join_passes(spec) + ")";
    return false;
}

// Blender names its ambient occlusion pass "AO" up to 4.5 and "Ambient Occlusion" from 5.0:
// either name asks for the one the file has.
std::string blender_pass_name(const OIIO::ImageSpec& spec, std::string_view layer,
                              const std::string& name) {
    static const std::string kAmbientOcclusion[] = {"AO", "Ambient Occlusion"};
    for (int i = 0; i < 2; ++i)
        if (name == kAmbientOcclusion[i] && !has_pass(spec, in_layer(layer, name)) &&
            has_pass(spec, in_layer(layer, kAmbientOcclusion[1 - i])))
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

std::vector<std::string> view_layers(const OIIO::ImageSpec& spec) {
    std::vector<std::string> layers;
    for (const std::string& channel : spec.channelnames) {
        const ChannelNameParts parts = split_channel_name(channel);
        if (parts.layer.empty() || parts.layer == kCompositeLayer) continue;
        if (std::find(layers.begin(), layers.end(), parts.layer) == layers.end())
            layers.push_back(parts.layer);
    }
    return layers;
}

std::vector<std::string> pass_names(const OIIO::ImageSpec& spec) {
    std::vector<std::string> passes;
    for (const std::string& channel : spec.channelnames) {
        const std::string pass = split_channel_name(channel).full_pass();
        if (std::find(passes.begin(), passes.end(), pass) == passes.end()) passes.push_back(pass);
    }
    return passes;
}

std::vector<int> pass_channels(const OIIO::ImageSpec& spec, std::string_view full_pass) {
    std::vector<int> channels;
    for (int i = 0; i < spec.nchannels; ++i)
        if (split_channel_name(spec.channelnames[size_t(i)]).full_pass() == full_pass)
            channels.push_back(i);
    std::stable_sort(channels.begin(), channels.end(), [&](int l, int r) {
        return canonical_rank(split_channel_name(spec.channelnames[size_t(l)]).channel) <
               canonical_rank(split_channel_name(spec.channelnames[size_t(r)]).channel);
    });
    return channels;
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
bool resolve_image(const OIIO::ImageSpec& spec, std::string_view filename,
                   std::string_view view_layer, const Requested& requested, const Default& fallback,
                   std::string& out, std::string& error) {
    if (!requested.name.empty())
        return lookup_requested(spec, filename, view_layer, requested.name, requested.option, out,
                                error);
    out = fallback.name;
    if (has_pass(spec, out)) return true;
    error = missing_pass(filename, out, spec, fallback.what);
    return false;
}

}  // namespace

bool resolve_passes(const OIIO::ImageSpec& spec, std::string_view filename,
                    std::string_view view_layer, const PassRequest& request, ResolvedPasses& out,
                    std::string& error) {
    const std::vector<std::string> layers = view_layers(spec);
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
    const bool denoised_by_cycles = has_pass(spec, noisy_image);
    auto wanted = [&](BufferKind k) { return request.wanted[size_t(k)]; };
    auto pass = [&](BufferKind k) -> std::string& { return r.pass[size_t(k)]; };

    if (wanted(BufferKind::Noisy) &&
        !resolve_image(spec, filename, view_layer, {request.noisy_pass, "--noisy-pass"},
                       {denoised_by_cycles ? noisy_image : combined, "the noisy image"},
                       pass(BufferKind::Noisy), error))
        return false;
    const std::string denoised_what = denoised_by_cycles
                                          ? "the denoised image"
                                          : "the denoised image, as there is no '" + noisy_image +
                                                "'; name one with --denoised-pass";
    if (wanted(BufferKind::Denoised) &&
        !resolve_image(
            spec, filename, view_layer, {request.denoised_pass, "--denoised-pass"},
            {denoised_by_cycles ? combined : in_layer(kCompositeLayer, "Combined"), denoised_what},
            pass(BufferKind::Denoised), error))
        return false;
    // Blender's Denoising Data passes: required when wanted.
    for (auto [kind, name] : {std::pair{BufferKind::Albedo, "Denoising Albedo"},
                              std::pair{BufferKind::Normal, "Denoising Normal"},
                              std::pair{BufferKind::Depth, "Denoising Depth"}}) {
        if (!wanted(kind)) continue;
        const std::string full = in_layer(view_layer, name);
        if (!has_pass(spec, full)) {
            const std::string what(buffer_kind_name(kind));
            error = missing_pass(filename, full, spec) +
                    "; render with the view layer's Denoising Data passes, or leave the " + what +
                    " out (use_" + what + " off: --no-use-" + what + ")";
            return false;
        }
        pass(kind) = full;
    }
    if (wanted(BufferKind::Visibility) && !request.visibility_pass.empty() &&
        !lookup_requested(spec, filename, view_layer,
                          blender_pass_name(spec, view_layer, request.visibility_pass),
                          "--visibility-pass", pass(BufferKind::Visibility), error))
        return false;
    out = std::move(r);
    return true;
}

OIIO::ImageBuf load_pass(const std::string& filename, std::string_view full_pass,
                         std::int64_t max_pixels, const std::function<bool()>& keep_going) {
    OIIO::ImageBuf result;
    auto fail = [&](const std::string& why) {
        result.errorfmt("{}: cannot read pass '{}': {}", filename, full_pass, why);
        return std::move(result);
    };
    if (std::string m = exr_header_problem(filename, max_pixels); !m.empty()) {
        result.errorfmt("{} (pass '{}')", m, full_pass);
        return result;
    }
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(filename);
    if (!in) return fail(OIIO::geterror());
    FileParts file;
    std::string layout_error;
    if (!read_file_parts(*in, filename, file, layout_error)) {
        result.errorfmt("{} (pass '{}')", layout_error, full_pass);
        return result;
    }
    const std::vector<int> merged = pass_channels(file.spec, full_pass);
    if (merged.empty()) {
        result.errorfmt("{}: no pass '{}' (have: {})", filename, full_pass, join_passes(file.spec));
        return result;
    }
    // A pass is read from its part: every channel of it must be in the same one.
    const int part = file.part_of[size_t(merged[0])];
    std::vector<int> channels;
    for (int c : merged) {
        if (file.part_of[size_t(c)] != part)
            return fail("its channels are in several parts of the file");
        channels.push_back(file.index_in_part[size_t(c)]);
    }
    const OIIO::ImageSpec& spec = file.parts[size_t(part)];
    const auto [lo, hi] = std::minmax_element(channels.begin(), channels.end());
    const int chbegin = *lo, chend = *hi + 1;
    // The channel range is read whole, then the pass's channels are copied out of it.
    const std::uint64_t bytes_per_pixel =
        sizeof(float) * (size_t(chend - chbegin) + channels.size());
    if (std::string m = oversized_image(spec, filename, max_pixels, bytes_per_pixel); !m.empty()) {
        result.errorfmt("{} (pass '{}')", m, full_pass);
        return result;
    }

    OIIO::ImageSpec range_spec(spec.width, spec.height, chend - chbegin, OIIO::TypeFloat);
    range_spec.x = spec.x;
    range_spec.y = spec.y;
    range_spec.z = spec.z;
    range_spec.depth = spec.depth;
    range_spec.full_x = spec.full_x;
    range_spec.full_y = spec.full_y;
    range_spec.full_width = spec.full_width;
    range_spec.full_height = spec.full_height;
    range_spec.channelnames.assign(spec.channelnames.begin() + chbegin,
                                   spec.channelnames.begin() + chend);
    // Below the limits a buffer can still be more than the memory left: an error, not an abort.
    try {
        OIIO::ImageBuf range(range_spec);
        StopAsker asker{keep_going};
        const bool read = in->read_image(part, 0, chbegin, chend, OIIO::TypeFloat,
                                         range.localpixels(), OIIO::AutoStride, OIIO::AutoStride,
                                         OIIO::AutoStride, asker.callback(), &asker);
        if (asker.stopped) return fail("cancelled");
        if (!read) {
            std::string why = in->geterror();
            return fail(why.empty() ? "read failed" : why);
        }
        std::vector<int> order;
        std::vector<std::string> names;
        for (int c : channels) {
            order.push_back(c - chbegin);
            names.push_back(split_channel_name(spec.channelnames[size_t(c)]).channel);
        }
        if (!OIIO::ImageBufAlgo::channels(result, range, int(order.size()), order, {}, names))
            return fail(result.geterror());
    } catch (const std::bad_alloc&) {
        return fail("out of memory for " + std::to_string(spec.width) + "x" +
                    std::to_string(spec.height) + " pixels");
    }
    OIIO::ImageSpec& out_spec = result.specmod();
    out_spec.alpha_channel = -1;
    out_spec.z_channel = -1;
    for (int c = 0; c < out_spec.nchannels; ++c) {
        if (out_spec.channelnames[size_t(c)] == "A") out_spec.alpha_channel = c;
        if (out_spec.channelnames[size_t(c)] == "Z" && out_spec.nchannels == 1)
            out_spec.z_channel = c;
    }
    return result;
}

OIIO::ImageBuf load_image(const std::string& filename, std::int64_t max_pixels) {
    auto failed = [&](const std::string& why) {
        OIIO::ImageBuf buf;
        buf.errorfmt("{}", why);
        return buf;
    };
    if (std::string m = exr_header_problem(filename, max_pixels); !m.empty()) return failed(m);
    OIIO::ImageBuf buf;
    if (!buf.init_spec(filename, 0, 0)) {  // the header only, to check the size first
        const std::string why = buf.geterror();
        return failed(filename + ": cannot read: " + (why.empty() ? "read failed" : why));
    }
    if (buf.deep()) return failed(filename + ": deep images are not supported");
    const OIIO::ImageSpec& spec = buf.spec();
    if (std::string m = oversized_image(spec, filename, max_pixels,
                                        sizeof(float) * std::uint64_t(std::max(spec.nchannels, 0)));
        !m.empty())
        return failed(m);
    try {
        if (!buf.read(0, 0, true, OIIO::TypeFloat)) {
            const std::string why = buf.geterror();
            return failed(filename + ": cannot read: " + (why.empty() ? "read failed" : why));
        }
    } catch (const std::bad_alloc&) {
        return failed(filename + ": cannot read: out of memory for " + std::to_string(spec.width) +
                      "x" + std::to_string(spec.height) + " pixels");
    }
    return buf;
}

}  // namespace sspc::oiio
