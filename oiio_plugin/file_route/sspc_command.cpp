// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc_command.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "atomic_output_file.hpp"
#include "checked_output_proxy.hpp"
#include "corrected_output.hpp"
#include "external_denoiser.hpp"
#include "frame_inputs.hpp"
#include "frame_sequence.hpp"
#include "interrupt_guard.hpp"
#include "layer_outcome.hpp"
#include "native_image.hpp"
#include "preview_image.hpp"
#include "progress_bar.hpp"
#include "reference_metrics.hpp"
#include "request_colour.hpp"
#include "run_report.hpp"
#include "sspc/exr/blender_passes.hpp"
#include "sspc/exr/channel_selection.hpp"
#include "sspc/exr/file_parts.hpp"
#include "sspc/exr/float_planes.hpp"
#include "sspc/exr/pass_correction.hpp"
#include "sspc/sspc.hpp"

namespace sspc::file_route {

namespace {

namespace fs = std::filesystem;

// Everything the stages of one run share, filled stage by stage.
struct Run {
    Run(const FileRequest& r, const RunHooks& h, const LayerStates* w, std::string l)
        : request(r), hooks(h), warm(w), label(std::move(l)) {}

    const FileRequest& request;
    const RunHooks& hooks;
    const LayerStates* warm;  // where each layer starts: the frame before, or warm_file
    LayerStates warm_file;    // read from --warm-start
    std::string label;        // "frame 7" in a sequence, for the progress bar
    AtomicOutputFile output_file, report_file, preview_file, state_file;
    RequestColour colour;
    std::array<exr::FileParts, 2> seeds;  // their headers, when there are seed files
    std::string base_name;                // seed A (or the separate noisy_a)
    NativeImage base;                     // its channels and metadata: the output's base
    exr::FileParts reference;             // the reference's headers, with one
    std::vector<std::string> layers;
    std::vector<LayerInputs> inputs;            // per layer
    std::vector<exr::FloatPlanes> references;   // per layer, with a reference
    std::vector<std::string> reference_passes;  // per layer, with a reference
    std::vector<LayerOutcome> outcomes;         // per layer
    bool cancelled = false;                     // RunHooks::progress said stop
    RunResult result;

    bool have_seeds() const { return request.seeds.size() == 2; }
    // False once the run is to stop: a signal arrived, or RunHooks::progress said stop (asked
    // with `fraction` of the whole run). Asked between the long steps outside the engine.
    bool keep_going(float fraction, std::string_view stage) {
        if (!cancelled && hooks.progress && !hooks.progress(fraction, stage)) cancelled = true;
        return !cancelled && !interrupt_requested();
    }
};

RunResult failed(const std::string& message, int code = kExitError) {
    RunResult r;
    r.exit_code = code;
    r.error = message;
    return r;
}

// Notes go to stderr (or the message hook) unless -q; details only with -v.
void say(const RunHooks& hooks, const std::string& text) {
    if (hooks.message)
        hooks.message(text);
    else
        std::fprintf(stderr, "sspc: %s\n", text.c_str());
}
void note(const Run& run, const std::string& text) {
    if (!run.request.quiet) say(run.hooks, text);
}
void detail(const Run& run, const std::string& text) {
    if (run.request.verbose) say(run.hooks, text);
}

// One estimate. An unbiased estimate of an error smaller than its noise can come out below
// zero; "~0" says so instead of printing what reads like a negative error.
std::string estimate_value(double v) {
    char text[32];
    std::snprintf(text, sizeof text, v < 0.0 ? "~0 (%.2g)" : "%.4g", v);
    return text;
}

// One line with the report's reference-free estimates, labelled as estimates.
std::string estimate_text(const sspc::Report& r) {
    const sspc::ErrorEstimates& e = r.estimates;
    char text[256];
    std::snprintf(text, sizeof text,
                  "estimated relMSE of each half alone (half the samples, no reference; %s): "
                  "noisy %s, denoised %s, corrected %s, output %s",
                  e.held_out ? "held out" : "in-sample, optimistic for the correction",
                  estimate_value(e.noisy).c_str(), estimate_value(e.denoised).c_str(),
                  estimate_value(e.corrected).c_str(), estimate_value(e.output).c_str());
    std::string s = text;
    if (r.safety_net_whole_frame) {
        s += "; safety net: the whole frame back to the denoised image (the correction was not "
             "estimated clearly better)";
    } else if (r.safety_net_tiles > 0) {
        std::snprintf(text, sizeof text, " (%.0f %% of the frame)",
                      100.0 * r.safety_net_denoised_share);
        s += "; safety net: " + std::to_string(r.safety_net_denoised) + " of " +
             std::to_string(r.safety_net_tiles) + " tiles back to the denoised image" + text;
    }
    return s;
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

std::string layer_label(const std::string& view_layer) {
    return view_layer.empty() ? std::string("sspc") : view_layer;
}

// The outputs of the request with the option that names each.
std::vector<std::pair<std::string, std::string>> named_outputs(const FileRequest& r) {
    std::vector<std::pair<std::string, std::string>> outputs = {{"-o", r.output}};
    if (!r.report.empty()) outputs.emplace_back("--report", r.report);
    if (!r.preview.empty()) outputs.emplace_back("--preview", r.preview);
    if (!r.save_state.empty()) outputs.emplace_back("--save-state", r.save_state);
    return outputs;
}

// The combinations of fields that cannot work; "" when they are consistent.
std::string check_request(const FileRequest& r) {
    const bool separate_only = r.seeds.empty();
    auto separate = [&](Half h, BufferKind k) { return !r.separate_file(h, k).empty(); };
    if (!separate_only && r.seeds.size() != 2)
        return "give two seed files (SEED_A.exr SEED_B.exr), got " + std::to_string(r.seeds.size());
    if (separate_only &&
        !(separate(Half::A, BufferKind::Noisy) && separate(Half::A, BufferKind::Denoised) &&
          separate(Half::B, BufferKind::Noisy) && separate(Half::B, BufferKind::Denoised)))
        return "give SEED_A.exr SEED_B.exr, or at least --noisy-a, --denoised-a, --noisy-b "
               "and --denoised-b";
    if (!separate_only && same_file(r.seeds[0], r.seeds[1]) && !r.options.allow_dependent_halves)
        return r.seeds[0] + " and " + r.seeds[1] +
               " name the same file: the halves must be two renders with different seeds "
               "(--allow-dependent-halves corrects them anyway, for experiments)";
    if (r.output.empty()) return "no output: give -o OUT.exr";
    if (lower_extension(r.output) != ".exr")
        return r.output + ": the output is an OpenEXR file; name it *.exr";
    if (separate_only && r.view_layer == "all") return "--view-layer all needs seed files";
    if (separate_only && r.replace_combined) return "--replace-combined needs seed files";
    if (!RequestColour::available() && (!r.colorspace.empty() || !r.preview.empty()))
        return "this sspc was built without OpenColorIO: no --colorspace or --preview";
    const auto outputs = named_outputs(r);
    for (const auto& [option, path] : outputs) {
        if (r.overwrite_input) break;
        for (const std::string& input : r.input_files())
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
exr::FloatPlanes rgb_planes(const exr::PassImage& image) {
    return image.select(exr::select_channels(image.channel_names, exr::ChannelRole::Colour));
}

// Stage: the outputs are reserved first, so an unwritable place fails before any long work;
// then the colour management the request needs.
std::string reserve_outputs(Run& run) {
    const FileRequest& r = run.request;
    std::string error;
    for (const auto& [option, path] : named_outputs(r))
        for (const std::string& file : remove_debris(path))
            note(run, "removed " + file + ", left by an interrupted run");
    if (!run.output_file.reserve(r.output, error)) return error;
    if (!r.report.empty() && !run.report_file.reserve(r.report, error)) return error;
    if (!r.preview.empty() && !run.preview_file.reserve(r.preview, error)) return error;
    if (!r.save_state.empty() && !run.state_file.reserve(r.save_state, error)) return error;
    std::string config;
    if (std::string m = run.colour.prepare(r, config); !m.empty()) return m;
    if (!config.empty()) detail(run, "OpenColorIO config: " + config);
    return {};
}

// Stage: every file must be readable and of one size before pixels are read; then the view
// layers to correct: --view-layer NAME or all, else the first (with a note when the file has
// several).
std::string read_headers(Run& run) {
    const FileRequest& r = run.request;
    std::string error;
    if (run.have_seeds())
        for (size_t h = 0; h < 2; ++h)
            if (!exr::read_file_parts(r.seeds[h], r.max_pixels, run.seeds[h], error)) return error;
    run.base_name = run.have_seeds() ? r.seeds[0] : r.separate_file(Half::A, BufferKind::Noisy);
    if (!read_native_image(run.base_name, r.max_pixels, run.base, error,
                           [&] { return run.keep_going(0.0f, "loading"); }))
        return error;
    if (run.have_seeds())
        if (std::string m = exr::window_mismatch(run.seeds[1].window, r.seeds[1],
                                                 run.base.file.window, run.base_name);
            !m.empty())
            return m;
    if (!r.reference.empty()) {
        if (!exr::read_file_parts(r.reference, r.max_pixels, run.reference, error)) return error;
        if (std::string m = exr::window_mismatch(run.reference.window, r.reference,
                                                 run.base.file.window, run.base_name);
            !m.empty())
            return m;
    }
    const exr::FileParts& base = run.base.file;
    detail(run, run.base_name + ": " + std::to_string(base.window.width) + "x" +
                    std::to_string(base.window.height) + ", " +
                    std::to_string(base.channel_names.size()) + " channels");

    if (!run.have_seeds()) {  // separate files: at most the name given for the SSPC pass
        run.layers = {r.view_layer};
        return {};
    }
    const std::vector<std::string> all = exr::view_layers(run.seeds[0].channel_names);
    if (all.empty())
        return r.seeds[0] +
               ": no view layers (channels: " + exr::channel_list(run.seeds[0].channel_names) +
               "); not a Blender multilayer EXR: give passes with --noisy-a etc.";
    if (r.view_layer == "all") {
        run.layers = all;
    } else if (!r.view_layer.empty()) {
        run.layers = {r.view_layer};
    } else {
        run.layers = {all[0]};
        if (all.size() > 1)
            note(run, "correcting view layer '" + all[0] + "' of " + join(all) +
                          " (--view-layer NAME or all chooses)");
    }
    return {};
}

// Stage: the networks each layer starts from (--warm-start, unless a sequence hands them
// over), one for every layer to correct.
std::string read_warm_start(Run& run) {
    const FileRequest& r = run.request;
    std::string error;
    if (!run.warm && !r.warm_start.empty()) {
        if (!read_layer_states(r.warm_start, run.warm_file, error)) return error;
        run.warm = &run.warm_file;
    }
    if (!run.warm) return {};
    for (const std::string& layer : run.layers)
        if (!run.warm->find(layer))
            return (r.warm_start.empty() ? std::string("the frame before")
                                         : "--warm-start " + r.warm_start) +
                   " has no network for view layer '" + layer + "' (it has " +
                   (run.warm->layers.empty() ? "none" : run.warm->names()) + ")";
    return {};
}

// The denoised images of layer i made by the request's denoiser from its scene-linear inputs.
std::string denoise_layer(Run& run, size_t i) {
    LayerInputs& in = run.inputs[i];
    std::string error;
    if (!run.keep_going(0.0f, "denoising")) return "cancelled";
    if (!run_external_denoiser(run.request.denoiser, in, error)) return error;
    for (Half h : kBothHalves)
        detail(run, layer_label(run.layers[i]) + ": " + buffer_name(h, BufferKind::Denoised) +
                        " = " + in.source(h, BufferKind::Denoised));
    return {};
}

// Stage: every layer's inputs, loaded, checked and in scene-linear before the first
// correction starts.
std::string load_inputs(Run& run) {
    const FileRequest& r = run.request;
    std::string error;
    run.inputs.resize(run.layers.size());
    int composite_users = 0;
    for (size_t i = 0; i < run.layers.size(); ++i) {
        LayerInputs& in = run.inputs[i];
        if (!load_layer_inputs(r, run.seeds, run.layers[i], run.base.file.window, run.base_name, in,
                               error, [&] { return run.keep_going(0.0f, "loading"); }))
            return error;
        if (r.replace_combined)
            if (std::string m = check_replace_combined(run.base, run.base_name, run.layers[i],
                                                       in.noisy_pass_in_base);
                !m.empty())
                return m;
        if (in.source(Half::A, BufferKind::Denoised).ends_with(": Composite.Combined"))
            ++composite_users;
        for (BufferKind k : kAllBufferKinds)
            for (Half h : kBothHalves)
                if (in.has(h, k))
                    detail(run, layer_label(run.layers[i]) + ": " + buffer_name(h, k) + " = " +
                                    in.source(h, k));
        // The colours (not the normal, visibility or depth) to scene-linear.
        for (BufferKind k : {BufferKind::Noisy, BufferKind::Denoised, BufferKind::Albedo})
            for (Half h : kBothHalves)
                if (in.has(h, k))
                    if (std::string m = run.colour.to_linear(in.buffer(h, k)); !m.empty())
                        return in.source(h, k) + ": " + m;
        if (r.denoiser)
            if (std::string m = denoise_layer(run, i); !m.empty()) return m;
    }
    if (composite_users > 1)
        note(run, "warning: several view layers use Composite.Combined as their denoised image");
    return {};
}

// Stage: the reference of each layer, in scene-linear (with --reference).
std::string load_references(Run& run) {
    const FileRequest& r = run.request;
    run.references.resize(run.layers.size());
    run.reference_passes.resize(run.layers.size());
    if (r.reference.empty()) return {};
    std::string error;
    for (size_t i = 0; i < run.layers.size(); ++i) {
        run.reference_passes[i] =
            reference_pass(run.reference.channel_names, r.reference, run.layers[i], error);
        if (run.reference_passes[i].empty()) return error;
        exr::PassImage ref;
        if (!exr::load_pass(r.reference, run.reference_passes[i], r.max_pixels, ref, error))
            return error;
        if (std::string m = run.colour.to_linear(ref); !m.empty()) return r.reference + ": " + m;
        run.references[i] = rgb_planes(ref);
    }
    return {};
}

// Fills the scene-linear images and the metrics of `o` from its inputs and result.
void measure_layer(const LayerInputs& in, const exr::FloatPlanes& reference,
                   const std::string& reference_file, const std::string& reference_pass,
                   LayerOutcome& o) {
    o.noisy_mean = exr::mean_of(rgb_planes(in.buffer(Half::A, BufferKind::Noisy)),
                                rgb_planes(in.buffer(Half::B, BufferKind::Noisy)));
    o.denoised_mean = exr::mean_of(rgb_planes(in.buffer(Half::A, BufferKind::Denoised)),
                                   rgb_planes(in.buffer(Half::B, BufferKind::Denoised)));
    o.corrected_linear = o.corrected.select({0, 1, 2});
    o.reference = reference;
    if (reference_file.empty()) return;
    LayerMetrics m;
    m.view_layer = o.view_layer;
    m.reference_file = reference_file;
    m.reference_pass = reference_pass;
    m.noisy = measure(o.noisy_mean, o.reference);
    m.denoised = measure(o.denoised_mean, o.reference);
    m.corrected = measure(o.corrected_linear, o.reference);
    o.metrics = m;
}

// Corrects layer `i` into run.outcomes[i]; "" or the problem (run.cancelled when stopped).
std::string correct_layer(Run& run, size_t i) {
    const FileRequest& r = run.request;
    const LayerInputs& in = run.inputs[i];
    LayerOutcome& o = run.outcomes[i];
    const std::string& layer = run.layers[i];
    o.view_layer = layer;
    o.noisy_pass_in_base = in.noisy_pass_in_base;
    for (BufferKind k : kAllBufferKinds)
        for (Half h : kBothHalves)
            if (in.has(h, k)) o.sources.emplace_back(buffer_name(h, k), in.source(h, k));
    ProgressBar bar(!r.quiet && !run.hooks.progress,
                    (run.label.empty() ? "" : run.label + ": ") + layer_label(layer));
    const std::string stage_prefix = run.layers.size() > 1 ? layer + ": " : "";
    auto progress = [&](float fraction, std::string_view stage) {
        if (!run.hooks.progress) return bar.update(fraction, stage);
        const float overall = (float(i) + fraction) / float(run.layers.size());
        if (interrupt_requested() ||
            !run.hooks.progress(overall, stage_prefix + std::string(stage)))
            run.cancelled = true;
        return !run.cancelled;
    };
    std::string error;
    const sspc::ModelState* warm = run.warm ? run.warm->find(layer) : nullptr;
    const bool ok = exr::correct_passes(
        in.half(Half::A), in.half(Half::B), r.options, &o.report, progress, o.corrected, error,
        {warm, in.motion_source.empty() ? nullptr : &in.motion, &o.state});
    bar.finish();
    if (!ok && !run.cancelled && !interrupt_requested())
        return (layer.empty() ? "" : layer + ": ") + error;
    if (!ok || run.cancelled) return "cancelled";  // even when it came with the final "done"
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.2f", o.report.total_seconds);
    detail(run, layer_label(layer) + ": corrected in " + seconds +
                    " s (features: " + join(o.report.features) + "; " +
                    std::to_string(o.report.adam_steps) + " Adam steps; " +
                    std::to_string(o.report.threads) + " threads, " + o.report.simd_target + ")");
    note(run, layer_label(layer) + ": " + estimate_text(o.report));
    if (!o.report.selection.empty())
        note(run, layer_label(layer) + ": auto chose " + o.report.selection);
    if (warm)
        detail(run, layer_label(layer) + ": started from the network of " +
                        std::to_string(warm->frames) + " earlier frame(s): " + warm->describe());
    if (warm && r.options.temporal_history) {
        char share[32];
        std::snprintf(share, sizeof share, "%.0f%%", 100.0 * o.report.temporal_history_share);
        if (o.report.temporal_history_used)
            detail(run, layer_label(layer) + ": temporal history: " + share +
                            " of the output from the frame before, moved along " +
                            in.motion_source);
        else
            note(run, layer_label(layer) + ": no temporal history: " +
                          (in.motion_source.empty()
                               ? "the seed files have no Vector pass (turn on the view "
                                 "layer's Vector pass, with motion blur off)"
                           : warm->history.empty()
                               ? "the state of the frame before holds no output (it had no "
                                 "Vector pass or depth)"
                               : "this frame has no depth (Denoising Depth)"));
    }
    if (!r.reference.empty() || !r.preview.empty())
        measure_layer(in, run.references[i], r.reference, run.reference_passes[i], o);
    if (std::string m = run.colour.from_linear(o.corrected); !m.empty())
        return "the corrected image: " + m;
    return {};
}

// Stage: the corrections, layer by layer.
std::string correct_layers(Run& run) {
    if (!run.request.options.safety_net)
        note(run, "no safety net (preset " + run.request.options.preset +
                      "): the output can be worse than the denoised input, as with the "
                      "official algorithm; --safety-net keeps the denoised image where the "
                      "correction is estimated worse");
    run.outcomes.resize(run.layers.size());
    for (size_t i = 0; i < run.layers.size(); ++i)
        if (std::string m = correct_layer(run, i); !m.empty()) return m;
    return {};
}

// Stage: the files, each written beside its target through its reserved descriptor with every
// write checked (checked_output_proxy.hpp).
std::string write_outputs(Run& run) {
    const FileRequest& r = run.request;
    std::string error;
    if (!add_corrected_passes(run.base, run.outcomes, r.replace_combined, error)) return error;
    add_sspc_metadata(run.base.file.parts[0], r.options, run.outcomes, r.colorspace,
                      r.replace_combined);
    CheckedOutputProxy output(run.output_file.descriptor(), run.output_file.temporary_path());
    if (!write_native_image(output, run.base, error,
                            [&] { return run.keep_going(1.0f, "writing"); }))
        return r.output + ": " + error;
    run.result.report = run_report(r.output, run.outcomes);
    if (!r.report.empty()) {
        CheckedOutputProxy file(run.report_file.descriptor(), run.report_file.temporary_path());
        if (!write_text_file(file, run.report_file.temporary_path(), run.result.report.to_json(),
                             error))
            return r.report + ": " + error;
    }
    if (!r.preview.empty()) {
        CheckedOutputProxy file(run.preview_file.descriptor(), run.preview_file.temporary_path());
        if (!write_preview(file, run.outcomes, run.colour, error)) return r.preview + ": " + error;
    }
    for (LayerOutcome& o : run.outcomes)
        run.result.states.layers.emplace_back(o.view_layer, std::move(o.state));
    if (!r.save_state.empty()) {
        CheckedOutputProxy file(run.state_file.descriptor(), run.state_file.temporary_path());
        if (!write_text_file(file, run.state_file.temporary_path(),
                             layer_states_bytes(run.result.states), error))
            return r.save_state + ": " + error;
    }
    return {};
}

// Stage: all the files renamed into place together, unless a signal arrived.
std::string commit_outputs(Run& run) {
    const FileRequest& r = run.request;
    if (interrupt_requested()) return "interrupted";
    std::string error;
    if (!run.output_file.commit(error)) return error;
    if (!r.report.empty() && !run.report_file.commit(error)) return error;
    if (!r.preview.empty() && !run.preview_file.commit(error)) return error;
    if (!r.save_state.empty() && !run.state_file.commit(error)) return error;
    detail(run, "wrote " + r.output);
    for (LayerOutcome& o : run.outcomes) {
        if (!o.metrics) continue;
        run.result.metrics_text += metrics_table(*o.metrics);
        run.result.images.push_back({o.view_layer, std::move(o.noisy_mean),
                                     std::move(o.denoised_mean), std::move(o.corrected_linear),
                                     std::move(o.reference)});
    }
    return {};
}

// One frame: every stage in order. `warm`: the networks to start from (nullptr: those of
// --warm-start, if any); `label` names the frame of a sequence.
RunResult run_frame(const FileRequest& request, const RunHooks& hooks, const LayerStates* warm,
                    const std::string& label = "") {
    if (std::string problem = check_request(request); !problem.empty())
        return failed(problem, kExitUsage);
    Run run(request, hooks, warm, label);
    using Stage = std::string (*)(Run&);
    for (Stage stage : {reserve_outputs, read_headers, read_warm_start, load_inputs,
                        load_references, correct_layers, write_outputs, commit_outputs}) {
        const std::string problem = stage(run);
        if (interrupt_requested()) {
            RunResult r = failed("interrupted; nothing written", 128 + interrupt_signal());
            r.interrupted = true;
            return r;
        }
        if (run.cancelled) {
            RunResult r = failed("cancelled; nothing written");
            r.cancelled = true;
            return r;
        }
        if (!problem.empty()) return failed(problem);
    }
    return std::move(run.result);
}

// With a reference, the temporal metrics of each layer from `before` (frame `previous`) to
// `now`, into the frame's metrics text and record.
void add_temporal_metrics(const std::vector<LayerImages>& now,
                          const std::vector<LayerImages>& before, int frame, int previous,
                          std::string& text, Record& record) {
    Record::List layers;
    for (const LayerImages& layer : now)
        for (const LayerImages& earlier : before)
            if (earlier.view_layer == layer.view_layer) {
                const TemporalMetrics m = measure_change(layer, earlier, frame, previous);
                text += temporal_line(m);
                layers.push_back(temporal_record(m).set("view_layer", m.view_layer));
            }
    if (!layers.empty()) record.set("temporal", layers);
}

// --frames: the frames in order, each from the networks of the one before; notes and the
// progress say which frame; with --reference, the temporal metrics of each frame after the
// first.
RunResult run_sequence(const FileRequest& request, const RunHooks& hooks) {
    int first = 0, last = 0;
    std::string error;
    if (!parse_frames(request.frames, first, last, error)) return failed(error, kExitUsage);
    if (std::string problem = check_sequence(request); !problem.empty())
        return failed(problem, kExitUsage);
    RunResult sequence;
    Record::List frames;
    LayerStates previous;
    std::vector<LayerImages> previous_images;
    const int count = last - first + 1;
    for (int frame = first; frame <= last; ++frame) {
        const std::string label = "frame " + std::to_string(frame);
        RunHooks frame_hooks;
        frame_hooks.message = [&](const std::string& text) { say(hooks, label + ": " + text); };
        if (hooks.progress)
            frame_hooks.progress = [&](float fraction, std::string_view stage) {
                return hooks.progress((float(frame - first) + fraction) / float(count),
                                      label + ": " + std::string(stage));
            };
        const FileRequest one = frame_request(request, frame, frame == first);
        RunResult r = run_frame(one, frame_hooks, frame == first ? nullptr : &previous, label);
        if (r.exit_code != kExitOk) {
            r.error = label + ": " + r.error +
                      (frame > first ? " (the frames before it are written)" : "");
            r.metrics_text = sequence.metrics_text + r.metrics_text;
            return r;
        }
        Record entry = Record::object().set("frame", frame).set("report", r.report);
        sequence.metrics_text += r.metrics_text;
        add_temporal_metrics(r.images, previous_images, frame, frame - 1, sequence.metrics_text,
                             entry);
        frames.push_back(entry);
        previous = std::move(r.states);
        previous_images = std::move(r.images);
    }
    sequence.report = Record::object().set("frames", frames);
    sequence.states = std::move(previous);
    return sequence;
}

}  // namespace

RunResult run_sspc(const FileRequest& request, const RunHooks& hooks) {
    return request.frames.empty() ? run_frame(request, hooks, nullptr)
                                  : run_sequence(request, hooks);
}

int run_sspc(const FileRequest& request) {
    const RunResult r = run_sspc(request, RunHooks{});
    if (r.exit_code == kExitUsage)
        std::fprintf(stderr, "sspc: error: %s (see sspc --help)\n", r.error.c_str());
    else if (r.interrupted)
        std::fprintf(stderr, "sspc: %s\n", r.error.c_str());
    else if (r.exit_code != kExitOk)
        std::fprintf(stderr, "sspc: error: %s\n", r.error.c_str());
    std::fputs(r.metrics_text.c_str(), stdout);
    return r.exit_code;
}

}  // namespace sspc::file_route
