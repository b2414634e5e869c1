// SPDX-License-Identifier: GPL-3.0-or-later
#include "model_training.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "error_estimate.hpp"
#include "parameter_network.hpp"
#include "patch_grid.hpp"
#include "random.hpp"

namespace sspc {

std::string Model::describe() const {
    std::string f;
    for (const std::string& n : features.names()) f += (f.empty() ? "" : "+") + n;
    return "window " + std::to_string(window) + ", " + std::to_string(hidden_layers) + "x" +
           std::to_string(hidden_width) + " network, " + (f.empty() ? "no features" : f);
}

Model options_model(const Options& o, const Features& given) {
    Model m;
    m.window = o.window, m.hidden_layers = o.hidden_layers, m.hidden_width = o.hidden_width;
    m.features = given;
    return m;
}

Model model_of(const ModelState& s) {
    Model m;
    m.window = s.window, m.hidden_layers = s.hidden_layers, m.hidden_width = s.hidden_width;
    m.features.albedo = s.albedo, m.features.normal = s.normal;
    m.features.visibility = s.visibility, m.features.depth = s.depth;
    return m;
}

std::vector<Plane> network_planes(const Features& f) {
    std::vector<Plane> p = {kNoisyR, kNoisyG, kNoisyB};
    if (f.albedo) p.insert(p.end(), {kAlbedoR, kAlbedoG, kAlbedoB});
    if (f.visibility) p.push_back(kVisibility);
    if (f.normal) p.insert(p.end(), {kNormalX, kNormalY, kNormalZ});
    p.insert(p.end(), {kDenoisedR, kDenoisedG, kDenoisedB});
    if (f.depth) p.push_back(kDepth);
    return p;
}

namespace {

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

// Patch images per network pass in training: 2 keep a 128^2 pass's activations (the
// paper's network: ~20 MB) in the last-level cache, which is faster than passing a whole
// batch at once or 4 (RESULTS.md, "Figures behind constants of the code").
constexpr int kImagesPerNetworkPass = 2;

// One network's training state and its step.
struct Trainer {
    const Frame& frame;
    const ParamLayout& layout;
    const Options& options;
    int window;
    const std::vector<Plane>& planes;
    const std::vector<Region>& patches;
    ParameterNetwork& network;
    StageTimer& timer;
    RunProgress& progress;
    std::vector<float> input, grad, pixel_loss;

    // One Adam step on the patches `batch` (indices into `patches`); `loss` receives
    // L = 0.5 mean(A vs y_B) + 0.5 mean(B vs y_A). The 2n patch images (A's, then B's) go
    // through network and combination a few at a time, their gradients accumulating, so
    // that every activation stays in cache: the same step as one big batch, faster. Where
    // patches of the step overlap away from their borders, the combination's result is
    // taken from the first (shared_interiors), so every image's gradient is kept for the
    // step. Each pass is a checkpoint; false when the run was cancelled (no step taken).
    bool step(const std::vector<int>& batch, double& loss) {
        const HalfFrame &a = frame.a, &b = frame.b;
        const int n = int(batch.size()), p = options.patch_size;
        const size_t in_size = size_t(network.padded_inputs()) * p * p;
        const size_t plane = size_t(p) * p, out_size = size_t(layout.count) * plane;
        const int per_pass = std::min(kImagesPerNetworkPass, 2 * n);
        input.resize(per_pass * in_size, 0.0f);  // padding channels stay zero
        grad.resize(2 * n * out_size);
        pixel_loss.resize(2 * n * plane);
        const float scale = float(0.5 / (double(n) * p * p * 3));
        // Image i of the 2n is patch batch[i % n] of half A (i < n) or of half B; both
        // halves' patches lie alike, so they share one plan of runs.
        std::vector<Region> regions(static_cast<size_t>(n));
        for (int i = 0; i < n; ++i) regions[size_t(i)] = patches[size_t(batch[size_t(i)])];
        const auto runs = shared_interiors(regions, network.receptive_radius());
        double sum = 0.0;
        for (int first = 0; first < 2 * n; first += per_pass) {
            const int count = std::min(per_pass, 2 * n - first);
#pragma omp parallel for schedule(static)
            for (int i = 0; i < count; ++i)
                gather_network_input(input.data() + i * in_size, first + i < n ? a : b, planes,
                                     regions[size_t((first + i) % n)]);
            timer.lap("training: gather");
            const float* params = network.forward(input.data(), count, p, p, true);
            timer.lap("training: network forward");
            for (int i = 0; i < count; ++i) {
                const int image = first + i, half_first = image < n ? 0 : n;
                const bool is_a = image < n;
                const Region& r = regions[size_t(image % n)];
                const std::vector<PatchRun>& image_runs = runs[size_t(image % n)];
                float* g = grad.data() + image * out_size;
                float* l = pixel_loss.data() + image * plane;
                std::vector<RowSpan> computed;
                for (const PatchRun& run : image_runs)
                    if (run.source < 0) computed.push_back({run.x, run.y, run.count});
                combine_train(g, l, is_a ? a : b, is_a ? b : a, layout, window, r, computed,
                              params + i * out_size, scale);
#pragma omp parallel for schedule(static)
                for (size_t j = 0; j < image_runs.size(); ++j) {
                    const PatchRun& run = image_runs[j];
                    if (run.source < 0) continue;
                    const Region& from = regions[size_t(run.source)];
                    const size_t at = size_t(run.y - r.y) * p + size_t(run.x - r.x);
                    const size_t from_at = size_t(run.y - from.y) * p + size_t(run.x - from.x);
                    const float* fg = grad.data() + (half_first + run.source) * out_size;
                    const float* fl = pixel_loss.data() + (half_first + run.source) * plane;
                    for (int c = 0; c < layout.count; ++c)
                        std::copy_n(fg + c * plane + from_at, run.count, g + c * plane + at);
                    std::copy_n(fl + from_at, run.count, l + at);
                }
                // The image's loss, summed as the kernel sums it: rows, then their total.
                double image_loss = 0.0;
                for (int y = 0; y < p; ++y) {
                    double row = 0.0;
                    for (int x = 0; x < p; ++x) row += l[size_t(y) * p + x];
                    image_loss += row;
                }
                sum += image_loss;
            }
            timer.lap("training: combination");
            network.backward(grad.data() + first * out_size, options.deterministic);
            timer.lap("training: network backward");
            if (!progress.checkpoint()) return false;
        }
        network.adam_step(frame.learning_rate);
        timer.lap("training: adam");
        loss = sum * scale;
        return true;
    }
};

// The held-out checkerboard: tiles of the patch grid at stride = size, tile (px, py) in
// fold (px + py) % 2.
struct Folds {
    int size = 0, sx = 0, sy = 0, nx = 0;
    std::vector<Region> tiles;
    Folds(int width, int height, int tile) : size(tile) {
        tiles = patch_grid(width, height, tile, tile);
        nx = (width + tile - 1) / tile;
        sx = tiles.front().x, sy = tiles.front().y;
    }
    int fold_of_tile(size_t t) const { return int(t % size_t(nx) + t / size_t(nx)) % 2; }
    int fold_of_pixel(int x, int y) const {
        return ((x - sx) / size + (y - sy) / size) % 2;  // x - sx >= 0: offsets are <= 0
    }
    std::vector<Region> of_fold(int k) const {
        std::vector<Region> r;
        for (size_t t = 0; t < tiles.size(); ++t)
            if (fold_of_tile(t) == k) r.push_back(tiles[t]);
        return r;
    }
};

// The part of `r` inside a width×height image.
Region clip(const Region& r, int width, int height) {
    const int x0 = std::max(r.x, 0), y0 = std::max(r.y, 0);
    const int x1 = std::min(r.x + r.width, width), y1 = std::min(r.y + r.height, height);
    return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

// The network's raw outputs for rows [first, first + rows) of the frame: layout.count
// planes of frame width × rows.
struct ParamRows {
    const float* data = nullptr;
    int first = 0, rows = 0;
};

// g over `region` of `half` into `out` (3 planes of the frame), reading the parameters of
// the pixels of `region` (which must lie in the rows of `params`) from `params`.
void combine_region(float* out, const HalfFrame& half, const ParamLayout& layout, int window,
                    const Region& region, ParamRows params, std::vector<float>& scratch) {
    const int w = half.width(), h = half.height();
    const size_t plane = size_t(w) * h, rplane = size_t(region.width) * region.height;
    const size_t param_plane = size_t(w) * params.rows;
    scratch.resize(rplane * size_t(layout.count + 3));
    float* rparams = scratch.data();
    float* rout = scratch.data() + rplane * layout.count;
    for (int c = 0; c < layout.count; ++c)
        for (int j = 0; j < region.height; ++j) {
            const float* src =
                params.data + c * param_plane + size_t(region.y + j - params.first) * w + region.x;
            std::copy(src, src + region.width, rparams + c * rplane + size_t(j) * region.width);
        }
    combine(rout, half, layout, window, region, rparams);
    for (int c = 0; c < 3; ++c)
        for (int j = 0; j < region.height; ++j) {
            const float* src = rout + c * rplane + size_t(j) * region.width;
            std::copy(src, src + region.width,
                      out + c * plane + size_t(region.y + j) * w + region.x);
        }
}

// Bytes per pixel of the buffers the engine keeps for the whole frame whatever the slab
// (the half frames, g_A and g_B, the held-out candidates, the estimates, the result): what
// a `fast` correction of 3840x2160 grew by less its slabs' buffers, plus a quarter
// (benchmarks/RESULTS.md, "Memory").
constexpr double kFrameBytesPerPixel = 192;
// The fewest rows a slab has (else the halo's repeated rows would cost more than the slab).
constexpr int kMinSlabRows = 32;

// Rows per inference slab: the whole frame without a budget, or what the budget leaves
// after the frame's own buffers, at the network's bytes per pixel of a batch of two.
int slab_rows(const Options& o, const ParameterNetwork& network, int width, int height, int halo) {
    if (o.memory_budget <= 0) return height;
    const double left =
        double(o.memory_budget) * (1 << 20) - kFrameBytesPerPixel * double(width) * double(height);
    const double per_row = network.inference_bytes_per_pixel(2) * double(width);
    const double rows = std::floor(left / per_row) - 2.0 * halo;
    return int(std::clamp(rows, double(std::min(kMinSlabRows, height)), double(height)));
}

// Runs the network over the frame, A and B as a batch of two, slab by slab of `slab` rows,
// and calls use(rows, params_a, params_b) for each slab's rows (a Region of full width).
// A slab's network input starts on a multiple of the network's row_alignment() and reaches
// `halo` rows (its bits_radius()) past it on either side, so its own rows get exactly the
// values of a whole-frame pass. Checkpoints after every layer. False: cancelled, or use()
// returned false.
template <class Use>
bool for_each_slab(ParameterNetwork& network, const Frame& frame, const std::vector<Plane>& planes,
                   int slab, int halo, StageTimer& timer, RunProgress& progress, Use&& use) {
    const int width = frame.width, height = frame.height;
    std::vector<float> input;
    for (int y = 0; y < height; y += slab) {
        const int end = std::min(height, y + slab);
        const int align = network.row_alignment();
        const int first = std::max(0, y - halo) / align * align;
        const int last = std::min(height, end + halo);
        const Region reach{0, first, width, last - first};
        const size_t in_size = size_t(network.padded_inputs()) * width * reach.height;
        input.assign(2 * in_size, 0.0f);
        gather_network_input(input.data(), frame.a, planes, reach);
        gather_network_input(input.data() + in_size, frame.b, planes, reach);
        timer.lap("inference: gather");
        if (!progress.checkpoint()) return false;
        const float* out = network.forward(input.data(), 2, reach.height, width, false,
                                           [&] { return progress.checkpoint(); });
        timer.lap("inference: network");
        if (!out) return false;
        const size_t out_size = size_t(network.outputs()) * width * reach.height;
        if (!use(Region{0, y, width, end - y}, ParamRows{out, first, reach.height},
                 ParamRows{out + out_size, first, reach.height}))
            return false;
    }
    return true;
}

// Pixels per band of the combination, each band a checkpoint: small enough that a cancel is
// noticed promptly on a large frame (benchmarks/cancel_latency.py), large enough that every
// thread has rows to do.
constexpr int kBandPixels = 1 << 16;

// g over `rows` (full width) of `half` into `out` (3 planes of the frame), band by band
// (the same values as one call: every pixel is computed alone). False: cancelled.
bool combine_rows(float* out, const HalfFrame& half, const ParamLayout& layout, int window,
                  const Region& rows, ParamRows params, std::vector<float>& scratch,
                  RunProgress& progress) {
    const int width = half.width();
    const int band = std::max(1, kBandPixels / std::max(1, width));
    for (int y = rows.y; y < rows.y + rows.height; y += band) {
        combine_region(out, half, layout, window,
                       {0, y, width, std::min(band, rows.y + rows.height - y)}, params, scratch);
        if (!progress.checkpoint()) return false;
    }
    return true;
}

// The network's weights and Adam's state with the model they belong to.
ModelState snapshot(const ParameterNetwork& network, const Model& model, Setting setting,
                    int frames) {
    ModelState s;
    s.setting = setting;
    s.window = model.window, s.hidden_layers = model.hidden_layers;
    s.hidden_width = model.hidden_width;
    s.albedo = model.features.albedo, s.normal = model.features.normal;
    s.visibility = model.features.visibility, s.depth = model.features.depth;
    s.network_inputs = network.inputs(), s.network_outputs = network.outputs();
    s.parameters = network.parameters();
    ParameterNetwork::OptimiserState adam = network.optimiser_state();
    s.adam_m = std::move(adam.m), s.adam_v = std::move(adam.v);
    s.adam_steps = adam.steps;
    s.frames = frames;
    return s;
}

// Starts `network` from a warm start's state, which must be of its shape.
void resume(ParameterNetwork& network, const ModelState& s) {
    if (s.network_inputs != network.inputs() || s.network_outputs != network.outputs())
        throw std::invalid_argument(
            "warm_start: the state's network has " + std::to_string(s.network_inputs) +
            " inputs and " + std::to_string(s.network_outputs) + " outputs, this model's " +
            std::to_string(network.inputs()) + " and " + std::to_string(network.outputs()));
    network.set_parameters(s.parameters);  // these throw on a size mismatch
    network.set_optimiser_state({s.adam_m, s.adam_v, s.adam_steps});
}

bool held_out_possible(const Options& o, int width, int height) {
    if (!o.held_out) return false;
    const Folds folds(width, height, o.patch_size);
    return folds.tiles.size() >= 2;
}

}  // namespace

int training_units(const Options& o, int width, int height) {
    const bool held_out = held_out_possible(o, width, height);
    return (held_out ? 2 : 1) * network_units(o, width, height);
}

int network_units(const Options& o, int width, int height) {
    const bool held_out = held_out_possible(o, width, height);
    const int stride = o.held_out ? o.patch_size : o.patch_stride;
    const int patches = int(patch_grid(width, height, o.patch_size, stride).size());
    const int networks = held_out ? 2 : 1;
    const int per_network = (patches + networks - 1) / networks;
    const int steps = (per_network + o.batch_size - 1) / o.batch_size;
    // Held out, each evaluation corrects the other fold; else the one network infers once.
    const int evaluations = held_out ? (o.early_stopping_patience > 0 ? o.epochs : 1) : 2;
    return (o.warmup_step ? 1 : 0) + o.epochs * steps + evaluations;
}

double estimate_over(const std::vector<float>& corrected_a, const std::vector<float>& corrected_b,
                     const Frame& frame, const std::vector<unsigned char>& mask) {
    const size_t pixels = size_t(frame.width) * frame.height;
    std::vector<float> error_a(pixels), error_b(pixels);
    estimate_error(error_a.data(), corrected_a.data(), frame.a, frame.b, frame.relative);
    estimate_error(error_b.data(), corrected_b.data(), frame.b, frame.a, frame.relative);
    return 0.5 * (masked_mean(error_a, &mask) + masked_mean(error_b, &mask));
}

void start_model(TrainedModel& result, const Frame& frame, const Model& model,
                 const Options& options, const ModelState* warm_start) {
    const size_t pixels = size_t(frame.width) * frame.height;
    result = TrainedModel{};
    result.model = model;
    result.held_out = held_out_possible(options, frame.width, frame.height);
    result.corrected_a.assign(3 * pixels, 0.0f);
    result.corrected_b.assign(3 * pixels, 0.0f);
    result.predicted.assign(pixels, 0);
    result.warm_start = warm_start;
}

bool train_network(TrainedModel& result, const Frame& frame, const Options& options,
                   StageTimer& timer, RunProgress& progress) {
    const auto start = Clock::now();
    const Model& model = result.model;
    const int width = frame.width, height = frame.height;
    const size_t pixels = size_t(width) * height;
    const ParamLayout layout = ParamLayout::make(options.setting, model.features);
    const std::vector<Plane> planes = network_planes(model.features);
    const bool held_out = result.held_out;
    const Folds folds(width, height, options.patch_size);
    const int k = result.networks_trained;

    // Which pixels this network predicts (and is scored on): the other fold's.
    std::vector<unsigned char> scored(pixels, 1);
    std::vector<float> candidate_a, candidate_b, scratch;
    std::vector<double> losses;

    const std::uint64_t seed = options.seed + 0x9E3779B97F4A7C15ull * std::uint64_t(k);
    ParameterNetwork network(int(planes.size()), layout.count, model.hidden_layers,
                             model.hidden_width, seed);
    const ModelState* warm = k == 0 ? result.warm_start : nullptr;
    if (warm) resume(network, *warm);
    const int frames = warm ? warm->frames + 1 : 1;
    result.network_parameters = network.parameter_count();
    result.network_inputs = network.inputs();
    result.network_outputs = network.outputs();
    // Held out (even when the frame is too small for it) the grid is the tiles'.
    const int stride = options.held_out ? options.patch_size : options.patch_stride;
    const std::vector<Region> patches =
        held_out ? folds.of_fold(k) : patch_grid(width, height, options.patch_size, stride);
    std::vector<Region> predicted;  // clipped tiles of the other fold
    if (held_out) {
        for (const Region& t : folds.of_fold(1 - k)) {
            const Region c = clip(t, width, height);
            if (c.width > 0 && c.height > 0) predicted.push_back(c);
        }
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                scored[size_t(y) * width + x] = folds.fold_of_pixel(x, y) == 1 - k;
    }
    Trainer trainer{frame,   layout, options,  model.window, planes, patches,
                    network, timer,  progress, {},           {},     {}};
    const int count = int(patches.size());
    SplitMix64 rng(seed ^ 0x5EEDC0FFEEull);  // a stream apart from the initialisation
    if (options.warmup_step) {
        std::vector<int> batch(size_t(std::min(options.batch_size, options.warmup_patches)));
        for (int& i : batch) i = int(rng.below(std::uint32_t(count)));
        double loss = 0.0;
        if (!trainer.step(batch, loss)) return false;
        result.warmup_loss += loss / result.networks();
        ++result.adam_steps;
        if (!progress.unit_done("warm-up")) return false;
    }

    // Held out: after every epoch, correct the other fold and keep the best epoch's
    // output (early stopping); without early stopping only the last epoch is scored.
    double best = std::numeric_limits<double>::infinity();
    int since_best = 0, best_epoch = 0;
    const int halo = network.bits_radius();
    const int slab = slab_rows(options, network, width, height, halo);
    result.inference_slabs = (height + slab - 1) / slab;
    auto evaluate = [&](int epoch) {  // false: cancelled
        candidate_a.assign(3 * pixels, 0.0f), candidate_b.assign(3 * pixels, 0.0f);
        const bool done =
            for_each_slab(network, frame, planes, slab, halo, timer, progress,
                          [&](const Region& rows, ParamRows pa, ParamRows pb) {
                              for (const Region& r : predicted) {
                                  const Region c = clip({r.x, r.y - rows.y, r.width, r.height},
                                                        width, rows.height);
                                  if (c.width <= 0 || c.height <= 0) continue;
                                  const Region part{c.x, c.y + rows.y, c.width, c.height};
                                  combine_region(candidate_a.data(), frame.a, layout, model.window,
                                                 part, pa, scratch);
                                  combine_region(candidate_b.data(), frame.b, layout, model.window,
                                                 part, pb, scratch);
                                  if (!progress.checkpoint()) return false;
                              }
                              timer.lap("held out: combination");
                              return true;
                          });
        if (!done) return false;
        const double e = estimate_over(candidate_a, candidate_b, frame, scored);
        result.estimate_per_epoch.push_back(e);  // network 0's epochs, then network 1's
        if (e < best) {
            best = e, since_best = 0;
            best_epoch = epoch;
            if (k == 0) result.state = snapshot(network, model, options.setting, frames);
            for (int c = 0; c < 3; ++c)
                for (size_t i = 0; i < pixels; ++i)
                    if (scored[i]) {
                        result.corrected_a[c * pixels + i] = candidate_a[c * pixels + i];
                        result.corrected_b[c * pixels + i] = candidate_b[c * pixels + i];
                    }
        } else {
            ++since_best;
        }
        timer.lap("held out: estimate");
        return true;
    };

    std::vector<int> order(static_cast<size_t>(count));
    for (int e = 0; e < options.epochs; ++e) {
        std::iota(order.begin(), order.end(), 0);
        for (int i = count - 1; i > 0; --i)  // Fisher-Yates
            std::swap(order[size_t(i)], order[rng.below(std::uint32_t(i + 1))]);
        const int per_epoch = (count + options.batch_size - 1) / options.batch_size;
        double epoch_loss = 0.0;
        for (int s = 0; s < per_epoch; ++s) {
            const auto first = order.begin() + s * options.batch_size;
            const auto last = order.begin() + std::min(count, (s + 1) * options.batch_size);
            double loss = 0.0;
            if (!trainer.step(std::vector<int>(first, last), loss)) return false;
            epoch_loss += loss;
            ++result.adam_steps;
            if (!progress.unit_done("epoch " + std::to_string(e + 1) + "/" +
                                    std::to_string(options.epochs)))
                return false;
        }
        losses.push_back(epoch_loss / per_epoch);
        result.epochs_run = std::max(result.epochs_run, e + 1);
        if (held_out && (options.early_stopping_patience > 0 || e + 1 == options.epochs)) {
            if (!evaluate(e + 1) || !progress.unit_done("held-out estimate")) return false;
            if (options.early_stopping_patience > 0 &&
                since_best >= options.early_stopping_patience)
                break;
        }
    }
    if (held_out && options.epochs == 0 && !evaluate(0)) return false;
    result.best_epochs.push_back(held_out ? best_epoch : result.epochs_run);

    if (!held_out) {  // the one network corrects the whole frame
        result.state = snapshot(network, model, options.setting, frames);
        // Progress counts the network's pass (done with the last slab's) and the combination
        // as one unit each.
        const bool done = for_each_slab(
            network, frame, planes, slab, halo, timer, progress,
            [&](const Region& rows, ParamRows pa, ParamRows pb) {
                if (rows.y + rows.height == height && !progress.unit_done("inference"))
                    return false;
                const bool combined = combine_rows(result.corrected_a.data(), frame.a, layout,
                                                   model.window, rows, pa, scratch, progress) &&
                                      combine_rows(result.corrected_b.data(), frame.b, layout,
                                                   model.window, rows, pb, scratch, progress);
                timer.lap("inference: combination");
                return combined;
            });
        if (!done || !progress.unit_done("inference")) return false;
    }
    for (size_t i = 0; i < pixels; ++i) result.predicted[i] |= scored[i];
    result.network_losses.push_back(std::move(losses));
    ++result.networks_trained;

    // Mean loss per epoch over the networks that ran it.
    result.loss_per_epoch.clear();
    for (size_t e = 0;; ++e) {
        double sum = 0.0;
        int n = 0;
        for (const auto& l : result.network_losses)
            if (e < l.size()) sum += l[e], ++n;
        if (n == 0) break;
        result.loss_per_epoch.push_back(sum / n);
    }
    // The estimate of what is kept: held out, every pixel was predicted out of fold.
    result.estimate =
        estimate_over(result.corrected_a, result.corrected_b, frame, result.predicted);
    result.seconds += std::chrono::duration<double>(Clock::now() - start).count();
    timer.lap("held out: estimate");
    return true;
}

bool train_model(TrainedModel& result, const Frame& frame, const Model& model,
                 const Options& options, StageTimer& timer, RunProgress& progress,
                 const ModelState* warm_start) {
    start_model(result, frame, model, options, warm_start);
    while (result.networks_trained < result.networks())
        if (!train_network(result, frame, options, timer, progress)) return false;
    return true;
}

}  // namespace sspc
