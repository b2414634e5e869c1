// SPDX-License-Identifier: GPL-3.0-or-later
#include "frame_inputs.hpp"

#include "sspc/exr/blender_passes.hpp"
#include "sspc/exr/channel_selection.hpp"

namespace sspc::file_route {

namespace {

// Whether the request reads buffer `kind`: the options use it and, for visibility, a pass or
// files name it.
bool wanted(const FileRequest& r, BufferKind kind) {
    if (!sspc::uses(r.options, kind)) return false;
    if (kind != BufferKind::Visibility) return true;
    return !r.visibility_pass.empty() || !r.separate_file(Half::A, kind).empty() ||
           !r.separate_file(Half::B, kind).empty();
}

// The switch that turns a feature kind on, for errors: "use_depth (--use-depth)".
std::string switch_text(BufferKind kind) {
    const std::string name = "use_" + std::string(buffer_kind_name(kind));
    return name + " (" + command_line_flag(name) + ")";
}

}  // namespace

exr::PassImages LayerInputs::half(Half h) const {
    exr::PassImages p;
    for (BufferKind k : kAllBufferKinds)
        if (has(h, k)) p[k] = &buffers[size_t(h)][size_t(k)];
    return p;
}

namespace {

// The passes of seed `h` the request reads from its seed file (none without seed files).
bool resolve_seed_passes(const FileRequest& r, const exr::FileParts& seed, Half h,
                         std::string_view view_layer, exr::ResolvedPasses& passes,
                         std::string& error) {
    for (BufferKind k : kAllBufferKinds)
        if (!wanted(r, k) && !r.separate_file(h, k).empty()) {
            error = buffer_name(h, k) + " is given but " + switch_text(k) + " is off";
            return false;
        }
    if (r.denoiser && !r.separate_file(h, BufferKind::Denoised).empty()) {
        error = buffer_name(h, BufferKind::Denoised) + " is given but so is a denoiser (" +
                r.denoiser.name + ")";
        return false;
    }
    if (r.denoiser && !r.denoised_pass.empty()) {
        error = "denoised_pass is given but so is a denoiser (" + r.denoiser.name + ")";
        return false;
    }
    if (r.seeds.size() != 2) return true;
    exr::PassRequest request;
    request.noisy_pass = r.noisy_pass;
    request.denoised_pass = r.denoised_pass;
    request.visibility_pass = r.visibility_pass;
    for (BufferKind k : kAllBufferKinds)
        request.wanted[size_t(k)] = wanted(r, k) && r.separate_file(h, k).empty() &&
                                    !(k == BufferKind::Denoised && r.denoiser);
    return exr::resolve_passes(seed.channel_names, r.seeds[size_t(h)], view_layer, request, passes,
                               error);
}

// Loads buffer (h, k) from its separate file or its seed file's pass, if it has either, and
// checks its data window and channels.
bool load_buffer(const FileRequest& r, Half h, BufferKind k, const exr::ResolvedPasses& passes,
                 const exr::DataWindow& base, const std::string& base_name, LayerInputs& in,
                 std::string& error, const std::function<bool()>& keep_going) {
    const std::string& file = r.separate_file(h, k);
    exr::PassImage& buf = in.buffer(h, k);
    std::string& source = in.sources[size_t(h)][size_t(k)];
    if (!file.empty()) {
        if (!exr::load_image(file, r.max_pixels, buf, error)) return false;
        source = file;
    } else if (r.seeds.size() == 2 && !passes[k].empty()) {
        if (!exr::load_pass(r.seeds[size_t(h)], passes[k], r.max_pixels, buf, error, keep_going))
            return false;
        source = r.seeds[size_t(h)] + ": " + passes[k];
        if (h == Half::A && k == BufferKind::Noisy) in.noisy_pass_in_base = passes[k];
    } else {
        return true;
    }
    if (error = exr::window_mismatch(buf.window, source, base, base_name); !error.empty())
        return false;
    // Checked here, where the file and the pass are known (correct_passes() would name only the
    // buffer): e.g. an albedo pass that lost its B channel.
    const exr::ChannelRole role = exr::channel_role(k);
    if (exr::select_channels(buf.channel_names, role).empty()) {
        error = source + " has channels " + exr::channel_list(buf.channel_names) + " but the " +
                std::string(buffer_kind_name(k)) + " needs " +
                std::string(exr::needed_channels(role));
        return false;
    }
    return true;
}

// Every kind loaded for both seeds or neither, and without seed files at least the colours;
// "" or the problem.
std::string missing_buffer(const FileRequest& r, const LayerInputs& in) {
    for (BufferKind k : kAllBufferKinds) {
        if (in.has(Half::A, k) == in.has(Half::B, k)) continue;
        const Half given = in.has(Half::A, k) ? Half::A : Half::B;
        const Half missing = given == Half::A ? Half::B : Half::A;
        return std::string(buffer_kind_name(k)) + " is given for seed " +
               (given == Half::A ? "A" : "B") + " (" + in.source(given, k) + ") but not for seed " +
               (missing == Half::A ? "A" : "B") + ": give " +
               command_line_flag(buffer_name(missing, k)) +
               (k == BufferKind::Visibility ? " or --visibility-pass" : "");
    }
    if (r.seeds.size() != 2)
        for (BufferKind k : {BufferKind::Noisy, BufferKind::Denoised})
            for (Half h : kBothHalves)
                if (!in.has(h, k) && !(k == BufferKind::Denoised && r.denoiser))
                    return command_line_flag(buffer_name(h, k)) + " is needed without seed files";
    return {};
}

bool has_pass(const exr::FileParts& file, const std::string& pass) {
    for (const std::string& c : file.channel_names)
        if (c.size() > pass.size() && c.compare(0, pass.size(), pass) == 0 && c[pass.size()] == '.')
            return true;
    return false;
}

// The passes options.temporal_history reads besides the model's: seed A's Vector pass and,
// when the model does not read it anyway, both seeds' depth. Nothing without a Vector pass
// (Blender writes one only when the view layer's Vector pass is on).
bool load_history_passes(const FileRequest& r, const std::array<exr::FileParts, 2>& seeds,
                         std::string_view view_layer, const exr::DataWindow& base,
                         const std::string& base_name, LayerInputs& in, std::string& error,
                         const std::function<bool()>& keep_going) {
    if (!r.options.temporal_history || r.seeds.size() != 2) return true;
    const std::string prefix = view_layer.empty() ? "" : std::string(view_layer) + ".";
    const std::string vector = prefix + "Vector", depth = prefix + "Denoising Depth";
    if (!has_pass(seeds[0], vector)) return true;
    auto load = [&](Half h, const std::string& pass, exr::PassImage& buf, std::string& source) {
        if (!exr::load_pass(r.seeds[size_t(h)], pass, r.max_pixels, buf, error, keep_going))
            return false;
        source = r.seeds[size_t(h)] + ": " + pass;
        error = exr::window_mismatch(buf.window, source, base, base_name);
        return error.empty();
    };
    if (!in.has(Half::A, BufferKind::Depth)) {
        if (!has_pass(seeds[0], depth) || !has_pass(seeds[1], depth)) return true;
        for (Half h : kBothHalves)
            if (!load(h, depth, in.buffer(h, BufferKind::Depth),
                      in.sources[size_t(h)][size_t(BufferKind::Depth)]))
                return false;
    }
    if (!load(Half::A, vector, in.motion, in.motion_source)) return false;
    if (exr::select_channels(in.motion.channel_names, exr::ChannelRole::Vector).empty()) {
        error = in.motion_source + " has channels " + exr::channel_list(in.motion.channel_names) +
                " but the motion needs X, Y";
        return false;
    }
    return true;
}

}  // namespace

bool load_layer_inputs(const FileRequest& r, const std::array<exr::FileParts, 2>& seeds,
                       std::string_view view_layer, const exr::DataWindow& base,
                       const std::string& base_name, LayerInputs& out, std::string& error,
                       const std::function<bool()>& keep_going) {
    LayerInputs in;
    in.view_layer = std::string(view_layer);
    for (Half h : kBothHalves) {
        exr::ResolvedPasses passes;
        if (!resolve_seed_passes(r, seeds[size_t(h)], h, view_layer, passes, error)) return false;
        for (BufferKind k : kAllBufferKinds) {
            if (keep_going && !keep_going()) {  // a pass of a large frame takes a while
                error = "cancelled";
                return false;
            }
            if (!load_buffer(r, h, k, passes, base, base_name, in, error, keep_going)) return false;
        }
    }
    if (error = missing_buffer(r, in); !error.empty()) return false;
    if (!load_history_passes(r, seeds, view_layer, base, base_name, in, error, keep_going))
        return false;
    out = std::move(in);
    return true;
}

}  // namespace sspc::file_route
