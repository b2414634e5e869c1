#include "frame_inputs.hpp"

#include <filesystem>
#include <memory>

#include "sspc/oiio/blender_passes.hpp"
#include "sspc/oiio/channel_selection.hpp"
#include "sspc/oiio/exr_header_check.hpp"
#include "sspc/oiio/image_size_limit.hpp"

namespace sspc::cli {

namespace {

std::string window_text(const OIIO::ImageSpec& s) {
    return std::to_string(s.width) + "x" + std::to_string(s.height) + (s.x < 0 ? "" : "+") +
           std::to_string(s.x) + (s.y < 0 ? "" : "+") + std::to_string(s.y);
}

const std::string& separate_file(const SeparateFiles& files, BufferKind kind) {
    switch (kind) {
        case BufferKind::Noisy:
            return files.noisy;
        case BufferKind::Denoised:
            return files.denoised;
        case BufferKind::Albedo:
            return files.albedo;
        case BufferKind::Normal:
            return files.normal;
        case BufferKind::Visibility:
            return files.visibility;
        case BufferKind::Depth:
            return files.depth;
    }
    return files.noisy;
}

const std::string& resolved_pass(const oiio::ResolvedPasses& r, BufferKind kind) {
    switch (kind) {
        case BufferKind::Noisy:
            return r.noisy;
        case BufferKind::Denoised:
            return r.denoised;
        case BufferKind::Albedo:
            return r.albedo;
        case BufferKind::Normal:
            return r.normal;
        case BufferKind::Visibility:
            return r.visibility;
        case BufferKind::Depth:
            return r.depth;
    }
    return r.noisy;
}

// The channels buffer `kind` is read from (as post_correct() picks them) and what it needs.
oiio::ChannelRole channel_role(BufferKind kind) {
    switch (kind) {
        case BufferKind::Normal:
            return oiio::ChannelRole::Vector;
        case BufferKind::Visibility:
            return oiio::ChannelRole::Scalar;
        case BufferKind::Depth:
            return oiio::ChannelRole::Depth;
        default:
            return oiio::ChannelRole::Colour;
    }
}

const char* needed_channels(BufferKind kind) {
    switch (channel_role(kind)) {
        case oiio::ChannelRole::Colour:
            return "R, G, B (or one grey channel)";
        case oiio::ChannelRole::Vector:
            return "X, Y, Z (or R, G, B)";
        default:
            return "at least one channel";
    }
}

}  // namespace

const char* buffer_kind_name(BufferKind kind) {
    static const char* const kNames[] = {"noisy",  "denoised",   "albedo",
                                         "normal", "visibility", "depth"};
    return kNames[int(kind)];
}

oiio::PassBuffers LayerInputs::half(int h) const {
    auto at = [&](BufferKind k) -> const OIIO::ImageBuf* {
        return has(h, k) ? &buffers[size_t(h)][size_t(k)] : nullptr;
    };
    return {at(BufferKind::Noisy),  at(BufferKind::Denoised),   at(BufferKind::Albedo),
            at(BufferKind::Normal), at(BufferKind::Visibility), at(BufferKind::Depth)};
}

bool read_exr_header(const std::string& filename, std::int64_t max_pixels, OIIO::ImageSpec& spec,
                     std::string& error) {
    // OIIO calls an empty file "not an OpenEXR file", which sends the user looking for the
    // wrong problem (an interrupted copy or render, usually).
    std::error_code ec;
    if (std::filesystem::is_regular_file(filename, ec) &&
        std::filesystem::file_size(filename, ec) == 0) {
        error = filename + ": the file is empty (0 bytes)";
        return false;
    }
    error = oiio::exr_header_problem(filename, max_pixels);
    if (!error.empty()) return false;
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(filename);
    if (!in) {
        std::string why = OIIO::geterror();
        error = filename + ": cannot read: " + (why.empty() ? "unknown error" : why);
        return false;
    }
    if (std::string(in->format_name()) != "openexr") {
        error = filename + ": not an OpenEXR file (" + in->format_name() +
                "); sspc reads Blender multilayer EXRs (other formats: --noisy-a etc.)";
        return false;
    }
    spec = in->spec();
    if (spec.deep) {
        error = filename + ": deep images are not supported";
        return false;
    }
    if (in->seek_subimage(1, 0)) {
        error = filename + ": multi-part files are not supported (Blender writes one part)";
        return false;
    }
    error = oiio::oversized_image(spec, filename, max_pixels, spec.pixel_bytes(true));
    return error.empty();
}

std::string window_mismatch(const OIIO::ImageSpec& spec, std::string_view name,
                            const OIIO::ImageSpec& base, std::string_view base_name) {
    if (spec.x == base.x && spec.y == base.y && spec.width == base.width &&
        spec.height == base.height)
        return {};
    return std::string(name) + " is " + window_text(spec) + " but " + std::string(base_name) +
           " is " + window_text(base);
}

bool load_layer_inputs(const CommandLine& cl, const std::array<OIIO::ImageSpec, 2>& seed_specs,
                       std::string_view view_layer, const OIIO::ImageSpec& base,
                       const std::string& base_name, LayerInputs& out, std::string& error) {
    LayerInputs in;
    in.view_layer = std::string(view_layer);
    const bool have_seeds = cl.seeds.size() == 2;
    for (int h = 0; h < 2; ++h) {
        const SeparateFiles& files = h == 0 ? cl.a : cl.b;
        oiio::ResolvedPasses passes;
        if (have_seeds) {
            oiio::PassRequest request;
            request.noisy_pass = cl.noisy_pass;
            request.denoised_pass = cl.denoised_pass;
            request.noisy = files.noisy.empty();
            request.denoised = files.denoised.empty();
            request.albedo = files.albedo.empty();
            request.normal = files.normal.empty();
            request.depth = cl.use_depth && files.depth.empty();
            request.visibility_pass = files.visibility.empty() ? cl.visibility_pass : "";
            if (!oiio::resolve_passes(seed_specs[size_t(h)], cl.seeds[size_t(h)], view_layer,
                                      request, passes, error))
                return false;
        }
        for (int k = 0; k < kBufferKinds; ++k) {
            const BufferKind kind = BufferKind(k);
            const std::string& file = separate_file(files, kind);
            OIIO::ImageBuf& buf = in.buffers[size_t(h)][size_t(k)];
            std::string& source = in.sources[size_t(h)][size_t(k)];
            if (!file.empty()) {
                buf = oiio::load_image(file, cl.max_pixels);
                source = file;
            } else if (have_seeds && !resolved_pass(passes, kind).empty()) {
                buf = oiio::load_pass(cl.seeds[size_t(h)], resolved_pass(passes, kind),
                                      cl.max_pixels);
                source = cl.seeds[size_t(h)] + ": " + resolved_pass(passes, kind);
                if (h == 0 && kind == BufferKind::Noisy) in.noisy_pass_in_base = passes.noisy;
            } else {
                continue;
            }
            if (buf.has_error()) {
                error = buf.geterror();
                return false;
            }
            if (std::string m = window_mismatch(buf.spec(), source, base, base_name); !m.empty()) {
                error = m;
                return false;
            }
            // Checked here, where the file and the pass are known (post_correct() would name
            // only the buffer): e.g. an albedo pass that lost its B channel.
            if (oiio::select_channels(buf.spec(), channel_role(kind)).empty()) {
                error = source + " has channels " + oiio::channel_list(buf.spec()) + " but the " +
                        buffer_kind_name(kind) + " needs " + needed_channels(kind);
                return false;
            }
        }
    }
    for (int k = 0; k < kBufferKinds; ++k) {
        const BufferKind kind = BufferKind(k);
        if (in.has(0, kind) == in.has(1, kind)) continue;
        const int given = in.has(0, kind) ? 0 : 1;
        const char* name = buffer_kind_name(kind);
        error = std::string(name) + " is given for seed " + (given ? "B" : "A") + " (" +
                in.sources[size_t(given)][size_t(k)] + ") but not for seed " + (given ? "A" : "B") +
                ": give --" + name + (given ? "-a" : "-b") +
                (kind == BufferKind::Visibility ? " or --visibility-pass" : "") +
                (kind == BufferKind::Depth ? " or --use-depth" : "");
        return false;
    }
    if (!have_seeds) {
        for (BufferKind kind : {BufferKind::Noisy, BufferKind::Denoised})
            for (int h = 0; h < 2; ++h)
                if (!in.has(h, kind)) {
                    error = std::string("--") + buffer_kind_name(kind) + (h ? "-b" : "-a") +
                            " is needed without seed files";
                    return false;
                }
    }
    out = std::move(in);
    return true;
}

}  // namespace sspc::cli
