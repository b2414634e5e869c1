// correct(): validates the inputs, trains the parameter network on this frame alone and
// applies the combination to both halves. The training loop follows METHOD.md step by step.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <new>
#include <numeric>
#include <string>
#include <vector>

#include "random.hpp"
#include "sspc/combination.hpp"
#include "sspc/half_frame.hpp"
#include "sspc/parameter_network.hpp"
#include "sspc/patch_grid.hpp"
#include "sspc/sspc.hpp"
#include "thread_count_scope.hpp"

#ifndef SSPC_VERSION
#define SSPC_VERSION "0.0.0"
#endif

namespace sspc {

const char* version() { return SSPC_VERSION; }

namespace {

using Clock = std::chrono::steady_clock;

// Adds the time since construction (or the last lap) to a named report stage.
class StageTimer {
  public:
    explicit StageTimer(std::vector<std::pair<std::string, double>>& timings) : t_(timings) {}
    void lap(const std::string& stage) {
        const auto now = Clock::now();
        const double s = std::chrono::duration<double>(now - last_).count();
        last_ = now;
        for (auto& [name, seconds] : t_)
            if (name == stage) {
                seconds += s;
                return;
            }
        t_.emplace_back(stage, s);
    }

  private:
    std::vector<std::pair<std::string, double>>& t_;
    Clock::time_point last_ = Clock::now();
};

std::string size_text(const ImageView& v) {
    return std::to_string(v.width) + "x" + std::to_string(v.height);
}

// Every rule an input must follow, each failure naming the argument.
Status check_inputs(const MutableImageView& dst, const Inputs& in) {
    const ImageView& ref = in.noisy_a;
    struct Named {
        const char* name;
        const ImageView* view;
        int min_channels;
    };
    const Named colour[] = {{"noisy_a", &in.noisy_a, 3},
                            {"noisy_b", &in.noisy_b, 3},
                            {"denoised_a", &in.denoised_a, 3},
                            {"denoised_b", &in.denoised_b, 3}};
    const Named optional_pairs[][2] = {
        {{"albedo_a", &in.albedo_a, 3}, {"albedo_b", &in.albedo_b, 3}},
        {{"normal_a", &in.normal_a, 3}, {"normal_b", &in.normal_b, 3}},
        {{"visibility_a", &in.visibility_a, 1}, {"visibility_b", &in.visibility_b, 1}},
        {{"depth_a", &in.depth_a, 1}, {"depth_b", &in.depth_b, 1}}};

    auto check = [&](const Named& n) -> Status {
        const ImageView& v = *n.view;
        if (v.width <= 0 || v.height <= 0)
            return Status::invalid(std::string(n.name) + " is empty (" + size_text(v) + ")");
        if (v.width != ref.width || v.height != ref.height)
            return Status::invalid(std::string(n.name) + " is " + size_text(v) +
                                   " but noisy_a is " + size_text(ref));
        if (v.channels < n.min_channels)
            return Status::invalid(std::string(n.name) + " needs at least " +
                                   std::to_string(n.min_channels) + " channels (has " +
                                   std::to_string(v.channels) + ")");
        return Status::ok();
    };
    for (const Named& n : colour) {
        if (!n.view->present()) return Status::invalid(std::string(n.name) + " is missing");
        if (Status s = check(n); !s) return s;
    }
    for (const auto& pair : optional_pairs) {
        if (pair[0].view->present() != pair[1].view->present()) {
            const Named& given = pair[0].view->present() ? pair[0] : pair[1];
            const Named& missing = pair[0].view->present() ? pair[1] : pair[0];
            return Status::invalid(std::string(given.name) + " is given but " + missing.name +
                                   " is not: give both halves or neither");
        }
        for (const Named& n : pair)
            if (n.view->present())
                if (Status s = check(n); !s) return s;
    }
    if (!dst.present()) return Status::invalid("dst is missing");
    if (dst.width != ref.width || dst.height != ref.height)
        return Status::invalid("dst is " + size_text(dst) + " but noisy_a is " + size_text(ref));
    if (dst.channels < 3)
        return Status::invalid("dst needs at least 3 channels (has " +
                               std::to_string(dst.channels) + ")");
    return Status::ok();
}

// The network's input channels, in METHOD.md's order concat[y, albedo, visibility, normal, z],
// then depth; absent features are left out.
std::vector<Plane> network_planes(const Features& f) {
    std::vector<Plane> p = {kNoisyR, kNoisyG, kNoisyB};
    if (f.albedo) p.insert(p.end(), {kAlbedoR, kAlbedoG, kAlbedoB});
    if (f.visibility) p.push_back(kVisibility);
    if (f.normal) p.insert(p.end(), {kNormalX, kNormalY, kNormalZ});
    p.insert(p.end(), {kDenoisedR, kDenoisedG, kDenoisedB});
    if (f.depth) p.push_back(kDepth);
    return p;
}

// Copies `region` of each input plane of `half` into one NCHW image of the network batch.
void gather_network_input(float* dst, const HalfFrame& half, const std::vector<Plane>& planes,
                          const Region& region) {
    const size_t plane_size = size_t(region.width) * region.height;
    for (size_t c = 0; c < planes.size(); ++c)
        for (int j = 0; j < region.height; ++j) {
            const float* src = half.at(planes[c], region.x, region.y + j);
            std::copy(src, src + region.width, dst + c * plane_size + size_t(j) * region.width);
        }
}

// Patch images per network pass in training: 4 keep a 128^2 pass's activations (~40 MB for
// the paper's network) near the caches, measured ~30 % faster than passing 32 at once.
constexpr int kImagesPerNetworkPass = 4;

// One training run's state and its step.
struct Trainer {
    const HalfFrame& a;
    const HalfFrame& b;
    const ParamLayout& layout;
    const Options& options;
    const std::vector<Plane>& planes;
    const std::vector<Region>& patches;
    ParameterNetwork& network;
    float learning_rate;
    StageTimer& timer;
    std::vector<float> input, grad;

    // One Adam step on the patches `batch` (indices into `patches`); returns the loss
    // L = 0.5 mean(A vs y_B) + 0.5 mean(B vs y_A). The 2n patch images (A's, then B's) go
    // through network and combination a few at a time, their gradients accumulating, so
    // that every activation stays in cache: the same step as one big batch, faster.
    double step(const std::vector<int>& batch) {
        const int n = int(batch.size()), p = options.patch_size;
        const size_t in_size = size_t(network.padded_inputs()) * p * p;
        const size_t out_size = size_t(layout.count) * p * p;
        const int per_pass = std::min(kImagesPerNetworkPass, 2 * n);
        input.resize(per_pass * in_size, 0.0f);  // padding channels stay zero
        grad.resize(per_pass * out_size);
        const float scale = float(0.5 / (double(n) * p * p * 3));
        double loss = 0.0;
        // Image i of the 2n is patch batch[i % n] of half A (i < n) or of half B.
        auto patch = [&](int i) { return patches[size_t(batch[size_t(i % n)])]; };
        for (int first = 0; first < 2 * n; first += per_pass) {
            const int count = std::min(per_pass, 2 * n - first);
#pragma omp parallel for schedule(static)
            for (int i = 0; i < count; ++i)
                gather_network_input(input.data() + i * in_size, first + i < n ? a : b, planes,
                                     patch(first + i));
            timer.lap("training: gather");
            const float* params = network.forward(input.data(), count, p, p, true);
            timer.lap("training: network forward");
            for (int i = 0; i < count; ++i) {
                const bool is_a = first + i < n;
                loss +=
                    combine_train(grad.data() + i * out_size, is_a ? a : b, is_a ? b : a, layout,
                                  options.window, patch(first + i), params + i * out_size, scale);
            }
            timer.lap("training: combination");
            network.backward(grad.data(), options.deterministic);
            timer.lap("training: network backward");
        }
        network.adam_step(learning_rate);
        timer.lap("training: adam");
        return loss * scale;
    }
};

Status run(const MutableImageView& dst, const Inputs& in, const Options& options, Report& report,
           const ProgressFn& progress) {
    const auto start = Clock::now();
    StageTimer timer(report.timings);
    const int width = in.noisy_a.width, height = in.noisy_a.height;
    const int radius = options.window / 2;
    const Region domain =
        patch_domain(width, height, options.patch_size, options.patch_stride, radius);
    const HalfFrame a(in.noisy_a, in.denoised_a, in.albedo_a, in.normal_a, in.visibility_a,
                      in.depth_a, domain);
    const HalfFrame b(in.noisy_b, in.denoised_b, in.albedo_b, in.normal_b, in.visibility_b,
                      in.depth_b, domain);
    const Features features = a.features();
    const ParamLayout layout = ParamLayout::make(options.setting, features);
    const std::vector<Plane> planes = network_planes(features);

    report.features = features.names();
    static const char* const kPlaneNames[kPlaneCount] = {
        "noisy",  "noisy",  "noisy",  "denoised", "denoised", "denoised",   "albedo",
        "albedo", "albedo", "normal", "normal",   "normal",   "visibility", "depth"};
    for (const HalfFrame* h : {&a, &b}) {
        for (int p = 0; p < kPlaneCount; ++p) {
            const Plane plane = Plane(p);
            if (h->nan_count(plane) == 0 && h->inf_count(plane) == 0) continue;
            const std::string name = std::string(kPlaneNames[p]) + (h == &a ? "_a" : "_b");
            auto it = std::find_if(report.non_finite.begin(), report.non_finite.end(),
                                   [&](const NonFiniteCount& c) { return c.buffer == name; });
            if (it == report.non_finite.end()) it = report.non_finite.insert(it, {name, 0, 0});
            it->nan += h->nan_count(plane);
            it->inf += h->inf_count(plane);
        }
    }

    // lr = scale * sqrt(mean((y_A - y_B)^2 / 4)), over the image's pixels and RGB.
    double diff = 0.0;
    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < height; ++y) {
            const float* pa = a.at(Plane(kNoisyR + c), 0, y);
            const float* pb = b.at(Plane(kNoisyR + c), 0, y);
            for (int x = 0; x < width; ++x) diff += double(pa[x] - pb[x]) * (pa[x] - pb[x]) / 4.0;
        }
    const float learning_rate =
        float(options.learning_rate_scale * std::sqrt(diff / (3.0 * width * height)));
    report.learning_rate = learning_rate;

    ParameterNetwork network(int(planes.size()), layout.count, options.hidden_layers,
                             options.hidden_width, options.seed);
    report.network_parameters = network.parameter_count();
    report.network_inputs = network.inputs();
    report.network_outputs = network.outputs();
    timer.lap("prepare");

    const std::vector<Region> patches =
        patch_grid(width, height, options.patch_size, options.patch_stride);
    const int count = int(patches.size());
    const int per_epoch = (count + options.batch_size - 1) / options.batch_size;
    const int total_steps = (options.warmup_step ? 1 : 0) + options.epochs * per_epoch;
    // Inference counts as two steps' worth of progress.
    const float progress_total = float(total_steps + 2);
    int done = 0;
    auto tick = [&](const std::string& stage) {
        return !progress || progress(float(done) / progress_total, stage);
    };

    Trainer trainer{a, b, layout, options, planes, patches, network, learning_rate, timer, {}, {}};
    SplitMix64 rng(options.seed ^ 0x5EEDC0FFEEull);  // a stream apart from the initialisation
    if (!tick("training")) return Status::cancelled();
    if (options.warmup_step) {
        std::vector<int> batch(size_t(std::min(options.batch_size, 16)));
        for (int& i : batch) i = int(rng.below(std::uint32_t(count)));
        report.warmup_loss = trainer.step(batch);
        ++done;
        if (!tick("warm-up")) return Status::cancelled();
    }
    std::vector<int> order(static_cast<size_t>(count));
    for (int e = 0; e < options.epochs; ++e) {
        std::iota(order.begin(), order.end(), 0);
        for (int i = count - 1; i > 0; --i)  // Fisher-Yates
            std::swap(order[size_t(i)], order[rng.below(std::uint32_t(i + 1))]);
        double epoch_loss = 0.0;
        for (int s = 0; s < per_epoch; ++s) {
            const auto first = order.begin() + s * options.batch_size;
            const auto last = order.begin() + std::min(count, (s + 1) * options.batch_size);
            epoch_loss += trainer.step(std::vector<int>(first, last));
            ++done;
            if (!tick("epoch " + std::to_string(e + 1) + "/" + std::to_string(options.epochs)))
                return Status::cancelled();
        }
        report.loss_per_epoch.push_back(epoch_loss / per_epoch);
    }
    report.adam_steps = done;

    // Inference: the network and g on the full frame for both halves.
    const Region image{0, 0, width, height};
    const size_t pixels = size_t(width) * height;
    const size_t in_size = size_t(network.padded_inputs()) * pixels;
    std::vector<float> input(2 * in_size, 0.0f);
    gather_network_input(input.data(), a, planes, image);
    gather_network_input(input.data() + in_size, b, planes, image);
    timer.lap("inference: gather");
    const float* params = network.forward(input.data(), 2, height, width, false);
    timer.lap("inference: network");
    if (!tick("inference")) return Status::cancelled();
    std::vector<float> ga(3 * pixels), gb(3 * pixels);
    combine(ga.data(), a, layout, options.window, image, params);
    ++done;
    if (!tick("inference")) return Status::cancelled();
    combine(gb.data(), b, layout, options.window, image, params + size_t(layout.count) * pixels);
    timer.lap("inference: combination");
    ++done;

    for (int c = 0; c < 3; ++c)
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const size_t i = size_t(c) * pixels + size_t(y) * width + x;
                dst.at(x, y, c) = std::max(0.5f * (ga[i] + gb[i]), 0.0f);
            }
    timer.lap("output");
    report.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (progress) progress(1.0f, "done");
    return Status::ok();
}

}  // namespace

Status correct(const MutableImageView& dst, const Inputs& inputs, const Options& options,
               Report* report, const ProgressFn& progress) {
    if (std::string problem = validate(options); !problem.empty())
        return Status::invalid("option " + problem);
    if (Status s = check_inputs(dst, inputs); !s) return s;
    Report local;
    Report& r = report ? *report : local;
    r = Report{};
    r.options = options;
    try {
        ThreadCountScope threads(options.threads);
        r.threads = omp_get_max_threads();
        r.simd_target = combination_simd_target();
        return run(dst, inputs, options, r, progress);
    } catch (const std::bad_alloc&) {
        return {Status::Code::Internal,
                "out of memory for a " + size_text(inputs.noisy_a) + " frame with these options"};
    } catch (const std::exception& e) {
        return {Status::Code::Internal, e.what()};
    }
}

}  // namespace sspc
