#include "sspc_command.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "atomic_output_file.hpp"
#include "checked_output_proxy.hpp"
#include "corrected_output.hpp"
#include "frame_inputs.hpp"
#include "interrupt_guard.hpp"
#include "layer_outcome.hpp"
#include "native_image.hpp"
#include "progress_bar.hpp"
#include "reference_metrics.hpp"
#include "run_report.hpp"
#include "sspc/oiio/blender_passes.hpp"
#include "sspc/oiio/channel_selection.hpp"
#include "sspc/oiio/float_planes.hpp"
#include "sspc/oiio/post_correct.hpp"
#include "sspc/sspc.hpp"
#ifdef SSPC_HAVE_OCIO
#include "color_management.hpp"
#include "preview_image.hpp"
#endif

namespace sspc::cli {

namespace {

namespace fs = std::filesystem;

RunResult failed(const std::string& message) {
    RunResult r;
    r.exit_code = kExitError;
    r.error = message;
    return r;
}

RunResult usage_failed(const std::string& message) {
    RunResult r = failed(message);
    r.exit_code = kExitUsage;
    return r;
}

RunResult interrupted() {
    RunResult r = failed("interrupted; nothing written");
    r.exit_code = 128 + interrupt_signal();
    r.interrupted = true;
    return r;
}

RunResult cancelled() {
    RunResult r = failed("cancelled; nothing written");
    r.cancelled = true;
    return r;
}

// Notes go to stderr (or the message hook) unless -q; details only with -v.
void say(const RunHooks& hooks, const std::string& text) {
    if (hooks.message)
        hooks.message(text);
    else
        std::fprintf(stderr, "sspc: %s\n", text.c_str());
}
// One line with the report's reference-free estimates, labelled as estimates.
std::string estimate_text(const sspc::Report& r) {
    const sspc::ErrorEstimates& e = r.estimates;
    char text[256];
    std::snprintf(text, sizeof text,
                  "estimated relMSE per half, no reference (%s): noisy %.4g, denoised %.4g, "
                  "corrected %.4g, output %.4g",
                  e.held_out ? "held out" : "in-sample, optimistic for the correction", e.noisy,
                  e.denoised, e.corrected, e.output);
    std::string s = text;
    if (r.safety_net_tiles > 0)
        s += "; safety net: " + std::to_string(r.safety_net_denoised) + " of " +
             std::to_string(r.safety_net_tiles) + " tiles back to the denoised image";
    return s;
}

void note(const CommandLine& cl, const RunHooks& hooks, const std::string& text) {
    if (!cl.quiet) say(hooks, text);
}
void detail(const CommandLine& cl, const RunHooks& hooks, const std::string& text) {
    if (cl.verbose) say(hooks, text);
}

bool same_file(const std::string& a, const std::string& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

std::string join(const std::vector<std::string>& parts) {
    std::string s;
    for (const std::string& p : parts) s += (s.empty() ? "" : ", ") + p;
    return s;
}

// The combinations of arguments that cannot work; "" when they are consistent.
std::string check_arguments(const CommandLine& cl) {
    const bool separate_only = cl.seeds.empty();
    if (!separate_only && cl.seeds.size() != 2)
        return "give two seed files (SEED_A.exr SEED_B.exr), got " +
               std::to_string(cl.seeds.size());
    if (separate_only && (cl.a.noisy.empty() || cl.a.denoised.empty() || cl.b.noisy.empty() ||
                          cl.b.denoised.empty()))
        return "give SEED_A.exr SEED_B.exr, or at least --noisy-a, --denoised-a, --noisy-b "
               "and --denoised-b";
    if (cl.output.empty()) return "no output: give -o OUT.exr";
    if (lower_extension(cl.output) != ".exr")
        return cl.output + ": the output is an OpenEXR file; name it *.exr";
    if (separate_only && cl.view_layer == "all") return "--view-layer all needs seed files";
    if (separate_only && cl.replace_combined) return "--replace-combined needs seed files";
#ifndef SSPC_HAVE_OCIO
    if (!cl.colorspace.empty() || !cl.preview.empty())
        return "this sspc was built without OpenColorIO: no --colorspace or --preview";
#endif
    std::vector<std::pair<std::string, std::string>> outputs = {{"-o", cl.output}};
    if (!cl.report.empty()) outputs.emplace_back("--report", cl.report);
    if (!cl.preview.empty()) outputs.emplace_back("--preview", cl.preview);
    for (const auto& [option, path] : outputs) {
        if (cl.overwrite_input) break;
        for (const std::string& input : cl.input_files())
            if (same_file(path, input))
                return option + " " + path +
                       " is also an input; refusing to overwrite it "
                       "(--overwrite-input allows it)";
    }
    for (size_t i = 0; i < outputs.size(); ++i)
        for (size_t j = i + 1; j < outputs.size(); ++j)
            if (same_file(outputs[i].second, outputs[j].second))
                return outputs[i].first + " and " + outputs[j].first + " name the same file";
    return {};
}

// The RGB of a loaded colour buffer as float planes.
bool rgb_planes(const OIIO::ImageBuf& buf, oiio::FloatPlanes& out, std::string& error) {
    return oiio::read_float_planes(
        buf, oiio::select_channels(buf.spec(), oiio::ChannelRole::Colour), out, error);
}

std::string layer_label(const std::string& view_layer) {
    return view_layer.empty() ? std::string("sspc") : view_layer;
}

// The view layers to correct: --view-layer NAME or all, else the first (with a note when the
// file has several). Returns false with `error` for a file without view layers.
bool choose_view_layers(const CommandLine& cl, const RunHooks& hooks, const OIIO::ImageSpec& seed_a,
                        std::vector<std::string>& layers, std::string& error) {
    if (cl.seeds.empty()) {  // separate files: at most the name given for the SSPC pass
        layers = {cl.view_layer};
        return true;
    }
    const std::vector<std::string> all = oiio::view_layers(seed_a);
    if (all.empty()) {
        error = cl.seeds[0] + ": no view layers (channels: " + oiio::channel_list(seed_a) +
                "); not a Blender multilayer EXR: give passes with --noisy-a etc.";
        return false;
    }
    if (cl.view_layer == "all") {
        layers = all;
    } else if (!cl.view_layer.empty()) {
        layers = {cl.view_layer};
    } else {
        layers = {all[0]};
        if (all.size() > 1)
            note(cl, hooks,
                 "correcting view layer '" + all[0] + "' of " + join(all) +
                     " (--view-layer NAME or all chooses)");
    }
    return true;
}

// Fills the scene-linear images and the metrics of `o` from its inputs and result.
bool measure_layer(const LayerInputs& in, const oiio::FloatPlanes& reference,
                   const std::string& reference_file, const std::string& reference_pass,
                   LayerOutcome& o, std::string& error) {
    oiio::FloatPlanes ya, yb, za, zb;
    const oiio::PassBuffers a = in.half(0), b = in.half(1);
    if (!rgb_planes(*a.noisy, ya, error) || !rgb_planes(*b.noisy, yb, error) ||
        !rgb_planes(*a.denoised, za, error) || !rgb_planes(*b.denoised, zb, error) ||
        !oiio::read_float_planes(o.corrected, {0, 1, 2}, o.corrected_linear, error))
        return false;
    o.noisy_mean = oiio::mean_of(ya, yb);
    o.denoised_mean = oiio::mean_of(za, zb);
    o.reference = reference;
    if (reference_file.empty()) return true;
    LayerMetrics m;
    m.view_layer = o.view_layer;
    m.reference_file = reference_file;
    m.reference_pass = reference_pass;
    m.noisy = measure(o.noisy_mean, o.reference);
    m.denoised = measure(o.denoised_mean, o.reference);
    m.corrected = measure(o.corrected_linear, o.reference);
    o.metrics = m;
    return true;
}

}  // namespace

RunResult run_sspc(const CommandLine& cl, const RunHooks& hooks) {
    if (std::string problem = check_arguments(cl); !problem.empty()) return usage_failed(problem);
    if (cl.threads > 0) OIIO::attribute("threads", cl.threads);
    std::string error;

    // The outputs are reserved first, so an unwritable place fails before any long work.
    AtomicOutputFile output_file, report_file, preview_file;
    if (!output_file.reserve(cl.output, error)) return failed(error);
    if (!cl.report.empty() && !report_file.reserve(cl.report, error)) return failed(error);
    if (!cl.preview.empty() && !preview_file.reserve(cl.preview, error)) return failed(error);

#ifdef SSPC_HAVE_OCIO
    ColorManagement colour;
    std::string display = cl.preview_display, view = cl.preview_view;
    if (!cl.colorspace.empty() || !cl.preview.empty()) {
        if (!colour.load(error)) return failed(error);
        detail(cl, hooks, "OpenColorIO config: " + colour.config_path());
        if (!cl.colorspace.empty())
            if (std::string m = colour.check_colorspace(cl.colorspace); !m.empty())
                return failed(m);
        if (!cl.preview.empty())
            if (std::string m = colour.resolve_display_view(display, view); !m.empty())
                return failed(m);
    }
#endif

    // Headers: every file must be readable and of one size before pixels are read.
    const bool have_seeds = cl.seeds.size() == 2;
    std::array<OIIO::ImageSpec, 2> seed_specs;
    if (have_seeds)
        for (size_t h = 0; h < 2; ++h)
            if (!read_exr_header(cl.seeds[h], cl.max_pixels, seed_specs[h], error))
                return failed(error);
    const std::string& base_name = have_seeds ? cl.seeds[0] : cl.a.noisy;
    NativeImage base;
    if (!read_native_image(base_name, cl.max_pixels, base, error)) return failed(error);
    if (have_seeds)
        if (std::string m = window_mismatch(seed_specs[1], cl.seeds[1], base.spec, base_name);
            !m.empty())
            return failed(m);
    OIIO::ImageSpec reference_spec;
    if (!cl.reference.empty()) {
        std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(cl.reference);
        if (!in) return failed(cl.reference + ": cannot read: " + OIIO::geterror());
        reference_spec = in->spec();
        if (std::string m = window_mismatch(reference_spec, cl.reference, base.spec, base_name);
            !m.empty())
            return failed(m);
    }
    detail(cl, hooks,
           base_name + ": " + std::to_string(base.spec.width) + "x" +
               std::to_string(base.spec.height) + ", " + std::to_string(base.spec.nchannels) +
               " channels");

    std::vector<std::string> layers;
    if (!choose_view_layers(cl, hooks, seed_specs[0], layers, error)) return failed(error);

    // Every layer's inputs, loaded and checked before the first correction starts.
    std::vector<LayerInputs> inputs(layers.size());
    int composite_users = 0;
    for (size_t i = 0; i < layers.size(); ++i) {
        if (!load_layer_inputs(cl, seed_specs, layers[i], base.spec, base_name, inputs[i], error))
            return failed(error);
        if (cl.replace_combined)
            if (std::string m = check_replace_combined(base, base_name, layers[i],
                                                       inputs[i].noisy_pass_in_base);
                !m.empty())
                return failed(m);
        if (inputs[i].sources[0][int(BufferKind::Denoised)].ends_with(": Composite.Combined"))
            ++composite_users;
        for (int h = 0; h < 2; ++h)
            for (int k = 0; k < kBufferKinds; ++k)
                if (inputs[i].has(h, BufferKind(k)))
                    detail(cl, hooks,
                           layer_label(layers[i]) + ": " + buffer_kind_name(BufferKind(k)) +
                               (h ? "_b" : "_a") + " = " + inputs[i].sources[size_t(h)][size_t(k)]);
    }
    if (composite_users > 1)
        note(cl, hooks,
             "warning: several view layers use Composite.Combined as their denoised image");

    std::vector<oiio::FloatPlanes> references(layers.size());
    std::vector<std::string> reference_passes(layers.size());
    if (!cl.reference.empty())
        for (size_t i = 0; i < layers.size(); ++i) {
            reference_passes[i] = reference_pass(reference_spec, cl.reference, layers[i], error);
            if (reference_passes[i].empty()) return failed(error);
            OIIO::ImageBuf ref = oiio::load_pass(cl.reference, reference_passes[i], cl.max_pixels);
            if (ref.has_error()) return failed(ref.geterror());
#ifdef SSPC_HAVE_OCIO
            if (!cl.colorspace.empty() &&
                !colour.convert(ref, cl.colorspace, OCIO_NAMESPACE::ROLE_SCENE_LINEAR, error))
                return failed(cl.reference + ": " + error);
#endif
            if (!rgb_planes(ref, references[i], error))
                return failed(cl.reference + ": " + reference_passes[i] + ": " + error);
        }

#ifdef SSPC_HAVE_OCIO
    if (!cl.colorspace.empty())
        for (LayerInputs& in : inputs)
            for (int h = 0; h < 2; ++h)
                for (BufferKind k : {BufferKind::Noisy, BufferKind::Denoised, BufferKind::Albedo})
                    if (in.has(h, k) &&
                        !colour.convert(in.buffers[size_t(h)][size_t(k)], cl.colorspace,
                                        OCIO_NAMESPACE::ROLE_SCENE_LINEAR, error))
                        return failed(in.sources[size_t(h)][size_t(k)] + ": " + error);
#endif

    // The corrections.
    const bool keep_linear = !cl.reference.empty() || !cl.preview.empty();
    std::vector<LayerOutcome> outcomes(layers.size());
    for (size_t i = 0; i < layers.size(); ++i) {
        const LayerInputs& in = inputs[i];
        LayerOutcome& o = outcomes[i];
        o.view_layer = layers[i];
        o.noisy_pass_in_base = in.noisy_pass_in_base;
        for (int h = 0; h < 2; ++h)
            for (int k = 0; k < kBufferKinds; ++k)
                if (in.has(h, BufferKind(k)))
                    o.sources.emplace_back(
                        std::string(buffer_kind_name(BufferKind(k))) + (h ? "_b" : "_a"),
                        in.sources[size_t(h)][size_t(k)]);
        ProgressBar bar(!cl.quiet && !hooks.progress, layer_label(layers[i]));
        bool hook_cancelled = false;
        const std::string stage_prefix = layers.size() > 1 ? layers[i] + ": " : "";
        auto progress = [&](float fraction, std::string_view stage) {
            if (!hooks.progress) return bar.update(fraction, stage);
            const float overall = (float(i) + fraction) / float(layers.size());
            if (interrupt_requested() ||
                !hooks.progress(overall, stage_prefix.empty() ? std::string(stage)
                                                              : stage_prefix + std::string(stage)))
                hook_cancelled = true;
            return !hook_cancelled;
        };
        const bool ok = oiio::post_correct(o.corrected, in.half(0), in.half(1), cl.options,
                                           &o.report, progress);
        bar.finish();
        if (!ok) {
            if (interrupt_requested()) return interrupted();
            if (hook_cancelled) return cancelled();
            return failed((layers[i].empty() ? "" : layers[i] + ": ") + o.corrected.geterror());
        }
        if (hook_cancelled) return cancelled();  // even when it came with the final "done"
        char seconds[32];
        std::snprintf(seconds, sizeof seconds, "%.2f", o.report.total_seconds);
        detail(cl, hooks,
               layer_label(layers[i]) + ": corrected in " + seconds +
                   " s (features: " + join(o.report.features) + "; " +
                   std::to_string(o.report.adam_steps) + " Adam steps; " +
                   std::to_string(o.report.threads) + " threads, " + o.report.simd_target + ")");
        note(cl, hooks, layer_label(layers[i]) + ": " + estimate_text(o.report));
        if (!o.report.selection.empty())
            note(cl, hooks, layer_label(layers[i]) + ": auto chose " + o.report.selection);
        if (keep_linear &&
            !measure_layer(in, references[i], cl.reference, reference_passes[i], o, error))
            return failed(error);
#ifdef SSPC_HAVE_OCIO
        if (!cl.colorspace.empty() &&
            !colour.convert(o.corrected, OCIO_NAMESPACE::ROLE_SCENE_LINEAR, cl.colorspace, error))
            return failed("the corrected image: " + error);
#endif
    }

    // The files: all written beside their targets, then renamed together.
    if (!add_corrected_passes(base, outcomes, cl.replace_combined, error)) return failed(error);
    add_sspc_metadata(base.spec, cl.options, outcomes, cl.colorspace, cl.replace_combined);
    // Each through its reserved descriptor, every write checked (checked_output_proxy.hpp).
    CheckedOutputProxy output_writer(output_file.descriptor(), output_file.temporary_path());
    if (!write_native_image(output_writer, output_file.temporary_path(), "openexr", base, error))
        return failed(cl.output + ": " + error);
    RunResult result;
    result.report_json = run_report_json(cl.output, outcomes);
    if (!cl.report.empty()) {
        CheckedOutputProxy report_writer(report_file.descriptor(), report_file.temporary_path());
        if (!write_text_file(report_writer, report_file.temporary_path(), result.report_json,
                             error))
            return failed(cl.report + ": " + error);
    }
#ifdef SSPC_HAVE_OCIO
    if (!cl.preview.empty()) {
        CheckedOutputProxy preview_writer(preview_file.descriptor(), preview_file.temporary_path());
        if (!write_preview(preview_writer, preview_file.temporary_path(), "", outcomes, colour,
                           display, view, error))
            return failed(cl.preview + ": " + error);
    }
#endif
    if (interrupt_requested()) return interrupted();
    if (!output_file.commit(error)) return failed(error);
    if (!cl.report.empty() && !report_file.commit(error)) return failed(error);
    if (!cl.preview.empty() && !preview_file.commit(error)) return failed(error);
    detail(cl, hooks, "wrote " + cl.output);

    for (const LayerOutcome& o : outcomes)
        if (o.metrics) result.metrics_text += metrics_table(*o.metrics);
    return result;
}

int run_sspc(const CommandLine& cl) {
    const RunResult r = run_sspc(cl, RunHooks{});
    if (r.exit_code == kExitUsage)
        std::fprintf(stderr, "sspc: error: %s (see sspc --help)\n", r.error.c_str());
    else if (r.interrupted)
        std::fprintf(stderr, "sspc: %s\n", r.error.c_str());
    else if (r.exit_code != kExitOk)
        std::fprintf(stderr, "sspc: error: %s\n", r.error.c_str());
    std::fputs(r.metrics_text.c_str(), stdout);
    return r.exit_code;
}

}  // namespace sspc::cli
