// SPDX-License-Identifier: GPL-3.0-or-later
// correct(): validates the inputs, trains the parameter network on this frame alone and
// applies the combination to both halves. The training loop follows METHOD.md step by step.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <new>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "error_estimate.hpp"
#include "model_selection.hpp"
#include "model_training.hpp"
#include "patch_grid.hpp"
#include "sspc/sspc.hpp"
#include "temporal_history.hpp"
#include "thread_count_scope.hpp"

#ifndef SSPC_VERSION
#define SSPC_VERSION "0.0.0"
#endif

namespace sspc {

const char* version() { return SSPC_VERSION; }

namespace {

std::string size_text(const ImageView& v) {
    return std::to_string(v.width) + "x" + std::to_string(v.height);
}

// Every rule an input must follow, each failure naming the buffer (buffer_name()).
Status check_inputs(const MutableImageView& dst, const Inputs& in) {
    const ImageView& ref = in.view(Half::A, BufferKind::Noisy);
    auto check = [&](Half h, BufferKind k) -> Status {
        const ImageView& v = in.view(h, k);
        const std::string name = buffer_name(h, k);
        if (v.width <= 0 || v.height <= 0)
            return Status::invalid(name + " is empty (" + size_text(v) + ")");
        if (v.width != ref.width || v.height != ref.height)
            return Status::invalid(name + " is " + size_text(v) + " but noisy_a is " +
                                   size_text(ref));
        if (v.channels < buffer_kind_channels(k))
            return Status::invalid(name + " needs at least " +
                                   std::to_string(buffer_kind_channels(k)) + " channels (has " +
                                   std::to_string(v.channels) + ")");
        return Status::ok();
    };
    // The required kinds first (so that a missing noisy_a is named before a size mismatch).
    for (BufferKind k : kAllBufferKinds) {
        if (!buffer_kind_required(k)) continue;
        for (Half h : kBothHalves) {
            if (!in.view(h, k).present()) return Status::invalid(buffer_name(h, k) + " is missing");
            if (Status s = check(h, k); !s) return s;
        }
    }
    for (BufferKind k : kAllBufferKinds) {
        if (buffer_kind_required(k)) continue;
        const bool a = in.view(Half::A, k).present(), b = in.view(Half::B, k).present();
        if (a != b)
            return Status::invalid(buffer_name(a ? Half::A : Half::B, k) + " is given but " +
                                   buffer_name(a ? Half::B : Half::A, k) +
                                   " is not: give both halves or neither");
        for (Half h : kBothHalves)
            if (in.view(h, k).present())
                if (Status s = check(h, k); !s) return s;
    }
    if (in.motion.present()) {
        if (in.motion.width != ref.width || in.motion.height != ref.height)
            return Status::invalid("motion is " + size_text(in.motion) + " but noisy_a is " +
                                   size_text(ref));
        if (in.motion.channels < 2)
            return Status::invalid("motion needs at least 2 channels (X, Y; has " +
                                   std::to_string(in.motion.channels) + ")");
    }
    if (!dst.present()) return Status::invalid("dst is missing");
    if (dst.width != ref.width || dst.height != ref.height)
        return Status::invalid("dst is " + size_text(dst) + " but noisy_a is " + size_text(ref));
    if (dst.channels < 3)
        return Status::invalid("dst needs at least 3 channels (has " +
                               std::to_string(dst.channels) + ")");
    return Status::ok();
}

// Counts of the non-finite samples each half's load replaced, per source buffer.
void count_non_finite(Report& report, const HalfFrame& a, const HalfFrame& b) {
    for (Half h : kBothHalves) {
        const HalfFrame& half = h == Half::A ? a : b;
        for (int p = 0; p < kPlaneCount; ++p) {
            const Plane plane = Plane(p);
            if (half.nan_count(plane) == 0 && half.inf_count(plane) == 0) continue;
            const std::string name = buffer_name(h, plane_source(plane));
            auto it = std::find_if(report.non_finite.begin(), report.non_finite.end(),
                                   [&](const NonFiniteCount& c) { return c.buffer == name; });
            if (it == report.non_finite.end()) it = report.non_finite.insert(it, {name, 0, 0});
            it->nan += half.nan_count(plane);
            it->inf += half.inf_count(plane);
        }
    }
}

// The views of half `h` that the model reads: features the options leave out are not even
// copied.
std::array<ImageView, kBufferKinds> used_views(const Inputs& in, Half h, const Options& o) {
    std::array<ImageView, kBufferKinds> views = in.views[size_t(h)];
    for (BufferKind k : kAllBufferKinds)
        if (!uses(o, k)) views[size_t(k)] = ImageView{};
    return views;
}

// Per pixel the mean of the halves' depth (one plane), non-finite depths kept as they are (the
// history then never matches there); empty when the frame has no depth.
std::vector<float> mean_depth(const Inputs& in) {
    const ImageView &a = in.view(Half::A, BufferKind::Depth),
                    &b = in.view(Half::B, BufferKind::Depth);
    if (!a.present()) return {};
    std::vector<float> depth(size_t(a.width) * a.height);
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            depth[size_t(y) * a.width + x] = 0.5f * (a.at(x, y, 0) + b.at(x, y, 0));
    return depth;
}

// A half-difference |y_A - y_B| / 2 counts at most this much in the learning rate: one
// firefly of 1e8 would otherwise set a step size that makes the network NaN after one step
// (tests/extremes/test_firefly_learning_rate.cpp). It lies above what real renders reach, so
// they keep the official rate exactly (RESULTS.md, "Figures behind constants of the code").
constexpr double kMaxHalfDifference = 100.0;

// lr = scale * sqrt(mean((y_A - y_B)^2 / 4)), over the image's pixels and RGB.
float learning_rate(const Frame& f, float scale) {
    double diff = 0.0;
    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < f.height; ++y) {
            const float* pa = f.a.at(Plane(kNoisyR + c), 0, y);
            const float* pb = f.b.at(Plane(kNoisyR + c), 0, y);
            for (int x = 0; x < f.width; ++x) {
                const double half =
                    std::min(std::abs(double(pa[x] - pb[x])) / 2.0, kMaxHalfDifference);
                diff += half * half;
            }
        }
    return float(scale * std::sqrt(diff / (3.0 * f.width * f.height)));
}

// Estimated relMSE (error_estimate.hpp), mean of A and B, of the half images that
// `estimate(dst, self, other)` scores.
template <class Estimate>
double estimate_halves(const Frame& f, const Estimate& estimate) {
    std::vector<float> ea(size_t(f.width) * f.height), eb(ea.size());
    estimate(ea.data(), f.a, f.b, 0);
    estimate(eb.data(), f.b, f.a, 1);
    return 0.5 * (masked_mean(ea, nullptr) + masked_mean(eb, nullptr));
}
double estimate_halves(const Frame& f, HalfImage image) {
    return estimate_halves(f, [&](float* dst, const HalfFrame& self, const HalfFrame& other, int) {
        estimate_error(dst, image, self, other, f.relative);
    });
}
double estimate_halves(const Frame& f, const std::vector<float>& ga, const std::vector<float>& gb) {
    return estimate_halves(f,
                           [&](float* dst, const HalfFrame& self, const HalfFrame& other, int h) {
                               estimate_error(dst, (h ? gb : ga).data(), self, other, f.relative);
                           });
}

// Options::temporal_history: blends both corrected halves towards the previous frame's output
// moved into this frame, per tile as history_weights() chooses, and reports the share taken.
void blend_history(TrainedModel& trained, const Frame& frame, const MovedHistory& history, int tile,
                   Report& report) {
    const int width = frame.width, height = frame.height;
    const std::vector<float> weights =
        history_weights(trained.corrected_a.data(), trained.corrected_b.data(), history, frame.a,
                        frame.b, frame.relative, tile);
    apply_history(trained.corrected_a.data(), history, width, height, weights, tile);
    apply_history(trained.corrected_b.data(), history, width, height, weights, tile);
    const int tiles_x = (width + tile - 1) / tile;
    double taken = 0.0;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            if (history.valid[size_t(y) * width + x])
                taken += 1.0 - weights[size_t(y / tile) * tiles_x + size_t(x / tile)];
    report.temporal_history_used = true;
    report.temporal_history_share = taken / (double(width) * height);
}

// What the next frame's history starts from: the output `dst` wrote and this frame's depth.
void keep_history(ModelState& state, const MutableImageView& dst, const std::vector<float>& depth) {
    const int width = dst.width, height = dst.height;
    const size_t pixels = size_t(width) * height;
    state.history_width = width, state.history_height = height;
    state.history.resize(4 * pixels);
    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                state.history[size_t(c) * pixels + size_t(y) * width + x] = dst.at(x, y, c);
    std::copy(depth.begin(), depth.end(), state.history.begin() + 3 * std::ptrdiff_t(pixels));
}

// The process's peak resident memory (VmHWM of /proc/self/status), 0 where there is none.
long long process_peak_memory() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::atoll(line.c_str() + 6) * 1024;
    return 0;
}

Status run(const MutableImageView& dst, const Inputs& in, const Options& options, Report& report,
           const ProgressFn& progress, const ExtraOutputs& extra) {
    const auto start = Clock::now();
    StageTimer timer(report.timings);
    const int width = in.view(Half::A, BufferKind::Noisy).width;
    const int height = in.view(Half::A, BufferKind::Noisy).height;
    const int stride = options.held_out ? options.patch_size : options.patch_stride;
    const Region domain =
        patch_domain(width, height, options.patch_size, stride, largest_window(options) / 2);
    RunProgress run_progress(progress, options.auto_select
                                           ? selection_units(options, width, height)
                                           : training_units(options, width, height));
    if (!run_progress.begin("preparing")) return Status::cancelled();
    HalfFrame half_a(used_views(in, Half::A, options), domain);
    if (!run_progress.checkpoint()) return Status::cancelled();
    Frame frame{std::move(half_a),
                HalfFrame(used_views(in, Half::B, options), domain),
                width,
                height,
                0.0f,
                {}};
    if (!run_progress.checkpoint()) return Status::cancelled();
    frame.learning_rate = learning_rate(frame, options.learning_rate_scale);
    frame.relative = relative_weights(frame.a, frame.b);
    report.learning_rate = frame.learning_rate;
    count_non_finite(report, frame.a, frame.b);
    const Features given = frame.a.features();
    timer.lap("prepare");

    if (!run_progress.begin("training")) return Status::cancelled();

    TrainedModel trained;
    if (in.warm_start) {
        if (!train_model(trained, frame, model_of(*in.warm_start), options, timer, run_progress,
                         in.warm_start))
            return Status::cancelled();
    } else if (options.auto_select) {
        if (!select_model(trained, report.candidates, report.selection, frame, given, options,
                          start, timer, run_progress))
            return Status::cancelled();
    } else {
        if (!train_model(trained, frame, options_model(options, given), options, timer,
                         run_progress))
            return Status::cancelled();
    }
    report.features = trained.model.features.names();
    report.loss_per_epoch = trained.loss_per_epoch;
    report.warmup_loss = trained.warmup_loss;
    report.adam_steps = trained.adam_steps;
    report.network_parameters = trained.network_parameters;
    report.network_inputs = trained.network_inputs;
    report.network_outputs = trained.network_outputs;
    report.inference_slabs = trained.inference_slabs;
    report.warm_start_frames = in.warm_start ? in.warm_start->frames : 0;
    if (extra.model_state) *extra.model_state = std::move(trained.state);
    if (options.auto_select) {  // what the chosen model was trained with
        report.options.window = trained.model.window;
        report.options.hidden_layers = trained.model.hidden_layers;
        report.options.use_albedo = trained.model.features.albedo;
        report.options.use_normal = trained.model.features.normal;
        report.options.use_visibility = trained.model.features.visibility;
    }

    ErrorEstimates& est = report.estimates;
    est.noisy = estimate_halves(frame, HalfImage::Noisy);
    est.denoised = estimate_halves(frame, HalfImage::Denoised);
    if (!run_progress.checkpoint()) return Status::cancelled();
    est.corrected = trained.estimate;
    est.held_out = trained.held_out;
    if (options.safety_net) {
        const int tile = options.safety_tile;
        const SafetyNet net = safety_net(trained.corrected_a.data(), trained.corrected_b.data(),
                                         frame.a, frame.b, frame.relative, tile);
        apply_safety_net(trained.corrected_a.data(), frame.a, net.weights, tile);
        apply_safety_net(trained.corrected_b.data(), frame.b, net.weights, tile);
        report.safety_net_tiles = int(net.weights.size());
        report.safety_net_whole_frame = net.whole_frame_denoised;
        const int tiles_x = (width + tile - 1) / tile;
        double denoised_pixels = 0.0;
        for (size_t t = 0; t < net.weights.size(); ++t) {
            const float alpha = net.weights[t];
            report.safety_net_corrected += alpha == 1.0f;
            report.safety_net_denoised += alpha == 0.0f;
            const int x0 = int(t % size_t(tiles_x)) * tile, y0 = int(t / size_t(tiles_x)) * tile;
            denoised_pixels += (1.0 - alpha) * double(std::min(tile, width - x0)) *
                               double(std::min(tile, height - y0));
        }
        report.safety_net_denoised_share = denoised_pixels / (double(width) * height);
    }
    // The depth is averaged only for what uses it: this frame's history, or the next's.
    const bool moves_history = options.temporal_history && in.warm_start &&
                               !in.warm_start->history.empty() && in.motion.present();
    const std::vector<float> depth =
        moves_history || (options.temporal_history && extra.model_state) ? mean_depth(in)
                                                                         : std::vector<float>{};
    if (moves_history && !depth.empty())
        blend_history(trained, frame, move_history(*in.warm_start, in.motion, depth),
                      options.safety_tile, report);
    est.output = options.safety_net || report.temporal_history_used
                     ? estimate_halves(frame, trained.corrected_a, trained.corrected_b)
                     : est.corrected;
    est.valid = true;
    timer.lap("estimates");
    if (!run_progress.checkpoint()) return Status::cancelled();  // before writing anything

    const size_t pixels = size_t(width) * height;
    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const size_t i = size_t(c) * pixels + size_t(y) * width + x;
                dst.at(x, y, c) =
                    std::max(0.5f * (trained.corrected_a[i] + trained.corrected_b[i]), 0.0f);
            }
    if (extra.model_state && options.temporal_history && !depth.empty())
        keep_history(*extra.model_state, dst, depth);
    for (int h = 0; h < 2; ++h) {
        const MutableImageView& view = h ? extra.corrected_b : extra.corrected_a;
        if (!view.present()) continue;
        const std::vector<float>& g = h ? trained.corrected_b : trained.corrected_a;
        for (int c = 0; c < 3; ++c)
            for (int y = 0; y < height; ++y)
                for (int x = 0; x < width; ++x)
                    view.at(x, y, c) = g[size_t(c) * pixels + size_t(y) * width + x];
    }
    timer.lap("output");
    report.peak_memory_bytes = process_peak_memory();
    report.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (progress) progress(1.0f, "done");
    return Status::ok();
}

}  // namespace

// Halves whose every sample agrees within this relative difference count as the same image:
// renders with one seed are bit-identical (0) and a re-saved copy differs by rounding (half
// floats: 2^-11), while independent halves differ by their noise wherever there is any (on
// the order of 1 somewhere in any lit frame). Noise-free pixels (the background, a visible
// light) agree in independent halves too, which is why the largest difference decides.
constexpr double kDependentHalves = 1e-3;

// The largest |y_A - y_B| / (|y_A| + |y_B|) over the samples (RGB), non-finite ones skipped;
// nothing for a constant frame (black, or one flat colour), whose halves are alike without
// being dependent.
std::optional<double> halves_difference(const Inputs& in) {
    const ImageView &a = in.view(Half::A, BufferKind::Noisy),
                    &b = in.view(Half::B, BufferKind::Noisy);
    double largest = 0.0;
    bool constant = true;
    const float first = a.at(0, 0, 0);
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const double va = a.at(x, y, c), vb = b.at(x, y, c);
                if (!std::isfinite(va) || !std::isfinite(vb)) continue;
                constant = constant && va == first && vb == first;
                const double sum = std::abs(va) + std::abs(vb);
                if (sum > 0.0) largest = std::max(largest, std::abs(va - vb) / sum);
            }
    if (constant) return std::nullopt;
    return largest;
}

Status check_extra(const ExtraOutputs& extra, const ImageView& ref) {
    for (const auto& [name, view] : {std::pair{"corrected_a", &extra.corrected_a},
                                     std::pair{"corrected_b", &extra.corrected_b}}) {
        if (!view->present()) continue;
        if (view->width != ref.width || view->height != ref.height)
            return Status::invalid(
                std::string("extra output ") + name + " is " + std::to_string(view->width) + "x" +
                std::to_string(view->height) + " but noisy_a is " + size_text(ref));
        if (view->channels < 3)
            return Status::invalid(std::string("extra output ") + name +
                                   " needs at least 3 channels (has " +
                                   std::to_string(view->channels) + ")");
    }
    return Status::ok();
}

// The options a warm-started frame trains with: the state's model, one network in sample
// (held out, the state would have to be two networks), warm_start_epochs epochs, no warm-up
// step. For `auto` the state's model replaces the search (the model is kept across the
// sequence); any other preset's own model must be the state's.
Status warm_start_options(const Inputs& in, const Options& options, Options& out) {
    const ModelState& s = *in.warm_start;
    if (s.empty()) return Status::invalid("warm_start is an empty model state (nothing trained)");
    if (s.setting != options.setting)
        return Status::invalid(std::string("warm_start is a network of setting ") +
                               setting_name(s.setting) + " but option setting is " +
                               setting_name(options.setting));
    const Model state_model = model_of(s);
    for (auto [on, kind] :
         {std::pair{s.albedo, BufferKind::Albedo}, std::pair{s.normal, BufferKind::Normal},
          std::pair{s.visibility, BufferKind::Visibility}, std::pair{s.depth, BufferKind::Depth}})
        if (on && !in.view(Half::A, kind).present())
            return Status::invalid("warm_start's network reads " +
                                   std::string(buffer_kind_name(kind)) + " but this frame has no " +
                                   buffer_name(Half::A, kind) + "/" + buffer_name(Half::B, kind));
    if (!options.auto_select) {
        auto given = [&](BufferKind k) {
            return uses(options, k) && in.view(Half::A, k).present();
        };
        const Model own =
            options_model(options, {given(BufferKind::Albedo), given(BufferKind::Normal),
                                    given(BufferKind::Visibility), given(BufferKind::Depth)});
        if (own.describe() != state_model.describe())
            return Status::invalid("warm_start is a network of " + state_model.describe() +
                                   " but these options and inputs make " + own.describe() +
                                   ": start from a state of the same model, or from scratch");
    }
    const ImageView& noisy_a = in.view(Half::A, BufferKind::Noisy);
    if (!s.history.empty() &&
        (s.history_width != noisy_a.width || s.history_height != noisy_a.height))
        return Status::invalid("warm_start holds the output of a " +
                               std::to_string(s.history_width) + "x" +
                               std::to_string(s.history_height) + " frame but noisy_a is " +
                               size_text(noisy_a) + ": start this frame from scratch");
    out = options;
    out.window = s.window, out.hidden_layers = s.hidden_layers, out.hidden_width = s.hidden_width;
    out.use_albedo = s.albedo, out.use_normal = s.normal, out.use_visibility = s.visibility;
    out.use_depth = s.depth;
    if (options.held_out) out.patch_stride = options.patch_size;  // the grid it trained on
    out.held_out = false, out.early_stopping_patience = 0;
    out.auto_select = false, out.refit = false;
    out.epochs = options.warm_start_epochs;
    out.warmup_step = false;
    return Status::ok();
}

Status correct(const MutableImageView& dst, const Inputs& inputs, const Options& requested,
               Report* report, const ProgressFn& progress, const ExtraOutputs& extra) {
    if (std::string problem = validate(requested); !problem.empty())
        return Status::invalid("option " + problem);
    if (Status s = check_inputs(dst, inputs); !s) return s;
    Options options = requested;
    if (inputs.warm_start)
        if (Status s = warm_start_options(inputs, requested, options); !s) return s;
    const ImageView& noisy_a = inputs.view(Half::A, BufferKind::Noisy);
    if (Status s = check_extra(extra, noisy_a); !s) return s;
    Report local;
    Report& r = report ? *report : local;
    r = Report{};
    r.options = options;
    const std::optional<double> difference = halves_difference(inputs);
    r.halves_difference = difference.value_or(0.0);
    if (difference && *difference < kDependentHalves && !options.allow_dependent_halves) {
        char figure[32];
        std::snprintf(figure, sizeof figure, "%.3g", r.halves_difference);
        return Status::invalid(
            std::string("noisy_a and noisy_b are the same image (relative difference ") + figure +
            "): the two halves must be rendered with different seeds; allow_dependent_halves "
            "corrects them anyway, for experiments");
    }
    try {
        ThreadCountScope threads(options.threads);
        r.threads = omp_get_max_threads();
        r.simd_target = combination_simd_target();
        return run(dst, inputs, options, r, progress, extra);
    } catch (const std::invalid_argument& e) {  // a warm start's weights of another shape
        return Status::invalid(e.what());
    } catch (const std::bad_alloc&) {
        return {Status::Code::Internal,
                "out of memory for a " + size_text(noisy_a) + " frame with these options"};
    } catch (const std::exception& e) {
        return {Status::Code::Internal, e.what()};
    }
}

}  // namespace sspc
