// SPDX-License-Identifier: GPL-3.0-or-later
// Google Benchmark suite of the engine: the combination kernel, the network's training step
// and inference, and whole corrections of the 256x256 scenes, each with its achieved GFLOP/s
// and the fraction of this machine's measured FP32 peak.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "blocked_convolution.hpp"
#include "combination.hpp"
#include "parameter_network.hpp"
#include "patch_grid.hpp"
#include "peak_flops.hpp"
#include "random.hpp"
#include "random_frame.hpp"
#include "scene_loader.hpp"
#include "sspc/sspc.hpp"
#include "weight_gradient.hpp"

namespace sspc::bench {
namespace {

constexpr const char* kFormulas =
    R"(FLOP counts (an FMA counts 2; exp2 and log2 count the arithmetic of their polynomials):
  combination   pixels * (window^2 - 1) * f,  f = combination_flops_per_neighbour(layout, train)
                (combination.cpp states the count of each term)
  network       forward 2*M*pixels, training step 2*pixels*(2M + (M - M0)): forward, weight
                gradient, data gradient of every layer but the first; M = multiply-adds per
                pixel (paper: 20160), M0 = those of the first layer, pixels = 2 * batch * patch^2
  peak          measured by an FMA-only Highway kernel on the same threads (BM_PeakFma)
)";

double peak() {
    static const double value = measure_peak_flops(omp_get_max_threads());
    return value;
}

// ---- peak --------------------------------------------------------------------------------

void BM_PeakFma(benchmark::State& state) {
    double flops = 0;
    for (auto _ : state) flops = measure_peak_flops(int(state.range(0)), 0.2);
    state.counters["GFLOP/s"] = flops * 1e-9;
    state.SetLabel(peak_flops_target());
}
BENCHMARK(BM_PeakFma)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kMillisecond);

// ---- combination -------------------------------------------------------------------------

struct CombinationFixture {
    testing::RandomFrame a{256, 256, {true, true, true, false}, 1};
    testing::RandomFrame b{256, 256, {true, true, true, false}, 2};
};

void BM_Combination(benchmark::State& state) {
    static CombinationFixture frames;
    const Setting setting = Setting(state.range(0));
    const int window = int(state.range(1));
    const bool train = state.range(2) != 0;
    const Region region{0, 0, 256, 256};
    const Region domain = testing::domain_for(256, 256, region, window);
    const HalfFrame a = frames.a.half(domain), b = frames.b.half(domain);
    const ParamLayout layout = ParamLayout::make(setting, a.features());
    const auto params = testing::random_params(layout.count, region, 3);
    std::vector<float> out(size_t(std::max(3, layout.count)) * 256 * 256);
    for (auto _ : state) {
        if (train)
            benchmark::DoNotOptimize(
                combine_train(out.data(), a, b, layout, window, region, params.data(), 1e-5f));
        else
            combine(out.data(), a, layout, window, region, params.data());
        benchmark::ClobberMemory();
    }
    const double neighbours = 256.0 * 256 * (window * window - 1);
    const double flops = neighbours * combination_flops_per_neighbour(layout, train);
    state.counters["Mpixel/s"] =
        benchmark::Counter(256.0 * 256 * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["GFLOP/s"] =
        benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["peak_GFLOP/s"] = peak() * 1e-9;
    state.SetLabel(std::string("setting ") + setting_name(setting) +
                   (train ? " train" : " forward") + " " + combination_simd_target());
}
BENCHMARK(BM_Combination)
    ->ArgsProduct({{0, 1, 2, 3}, {7, 11, 15, 19}, {0, 1}})
    ->ArgNames({"setting", "window", "train"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// ---- network -----------------------------------------------------------------------------

// One Adam step's network work: forward, backward, update, on 2 * batch patches. GFLOP/s
// count the direct convolutions' multiply-adds (an effective rate where our Winograd
// kernels run, blocked_convolution.hpp).
void BM_NetworkTrainingStep(benchmark::State& state) {
    const int layers = int(state.range(0)), width = int(state.range(1)),
              batch = int(state.range(2));
    const int patch = 128, inputs = 13, outputs = 15;
    ParameterNetwork net(inputs, outputs, layers, width, 1);
    const int n = 2 * batch;
    std::vector<float> input(size_t(n) * net.padded_inputs() * patch * patch, 0.5f);
    std::vector<float> grad(size_t(n) * outputs * patch * patch, 1e-4f);
    const int per_pass = 2;  // as the engine does (model_training.cpp, kImagesPerNetworkPass)
    for (auto _ : state) {
        for (int first = 0; first < n; first += per_pass) {
            const int count = std::min(per_pass, n - first);
            benchmark::DoNotOptimize(net.forward(input.data(), count, patch, patch, true));
            net.backward(grad.data(), state.range(3) != 0);
        }
        net.adam_step(1e-3f);
    }
    const double pixels = double(n) * patch * patch;
    const double m = net.macs_per_pixel(), m0 = 9.0 * inputs * (layers > 0 ? width : outputs);
    state.counters["GFLOP/s"] = benchmark::Counter(2 * pixels * (2 * m + (m - m0)) * 1e-9,
                                                   benchmark::Counter::kIsIterationInvariantRate);
    state.counters["peak_GFLOP/s"] = peak() * 1e-9;
    state.SetLabel(state.range(3) ? "deterministic" : "fast reduction");
}
BENCHMARK(BM_NetworkTrainingStep)
    ->Args({8, 16, 16, 0})  // paper
    ->Args({8, 16, 16, 1})  // paper, deterministic
    ->Args({4, 16, 16, 0})  // fast
    ->ArgNames({"layers", "width", "batch", "deterministic"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One image's weight gradient of a 16 -> 16 layer, 128² (the kernel is single-threaded;
// GFLOP/s as BM_Convolve's, the direct sum's).
void BM_WeightGradient(benchmark::State& state) {
    const int side = 128, channels = 16;
    const size_t n = size_t(channels) * side * side;
    std::vector<float> x(n), g(n);
    SplitMix64 rng(5);
    for (float& v : x) v = float(rng.uniform());
    for (float& v : g) v = float(rng.uniform() - 0.5);
    std::vector<float> partial(weight_gradient_floats(channels, channels));
    for (auto _ : state) {
        weight_gradient(partial.data(), {x.data(), channels, side, side},
                        {g.data(), channels, side, side}, 0, side);
        benchmark::ClobberMemory();
    }
    state.counters["GFLOP/s"] =
        benchmark::Counter(2.0 * side * side * channels * channels * 9 * 1e-9,
                           benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_WeightGradient)->Unit(benchmark::kMillisecond)->UseRealTime();

// One image's 3×3 convolution pass of a 16 -> 16 layer, 128², with the bias and the ReLU
// (a forward pass), or through a gate (a backward-data pass); the kernel is single-threaded.
// GFLOP/s count the direct convolution's multiply-adds: Winograd's algorithm does fewer, so
// this is an effective rate.
void BM_Convolve(benchmark::State& state) {
    const int side = 128, channels = 16;
    const bool gated = state.range(0) != 0;
    const size_t n = size_t(channels) * side * side;
    std::vector<float> x(n), out(n), gate(n), oihw(size_t(channels) * channels * 9),
        bias(channels, 0.1f);
    SplitMix64 rng(5);
    for (float& v : x) v = float(rng.uniform());
    for (float& v : gate) v = float(rng.uniform() - 0.5);
    for (float& v : oihw) v = float(rng.uniform() - 0.5);
    std::vector<float> kernel(convolution_kernel_floats(channels, channels));
    pack_convolution_kernel(kernel.data(), oihw.data(), channels, channels);
    for (auto _ : state) {
        convolve(out.data(), {x.data(), channels, side, side}, kernel.data(), channels,
                 gated ? nullptr : bias.data(), !gated, gated ? gate.data() : nullptr, 0, side);
        benchmark::ClobberMemory();
    }
    state.counters["GFLOP/s"] =
        benchmark::Counter(2.0 * side * side * channels * channels * 9 * 1e-9,
                           benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Convolve)
    ->ArgName("gate")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_NetworkInference(benchmark::State& state) {
    const int side = int(state.range(0));
    ParameterNetwork net(13, 15, 8, 16, 1);
    std::vector<float> input(size_t(2) * net.padded_inputs() * side * side, 0.5f);
    for (auto _ : state) benchmark::DoNotOptimize(net.forward(input.data(), 2, side, side, false));
    state.counters["GFLOP/s"] =
        benchmark::Counter(2.0 * 2 * side * side * net.macs_per_pixel() * 1e-9,
                           benchmark::Counter::kIsIterationInvariantRate);
    state.counters["peak_GFLOP/s"] = peak() * 1e-9;
}
BENCHMARK(BM_NetworkInference)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

// ---- whole corrections of the 256x256 scenes ------------------------------------------------

// Loads a scene, runs correct() in the benchmark loop and sets the "relMSE" counter;
// false (and the benchmark skipped with the message) when loading or correcting failed.
bool run_scene(benchmark::State& state, const std::string& scene, const std::string& spp, bool nfor,
               const Options& options, SceneFrame& frame, Report& report) {
    std::string error;
    if (!load_scene(scene_data_dir(), scene, spp, frame, error, nfor)) {
        state.SkipWithError(error.c_str());
        return false;
    }
    std::vector<float> out(size_t(frame.width) * frame.height * 3);
    const MutableImageView dst =
        MutableImageView::interleaved(out.data(), frame.width, frame.height, 3);
    for (auto _ : state) {
        const Status s = correct(dst, frame.inputs(), options, &report);
        if (!s) {
            state.SkipWithError(s.message.c_str());
            return false;
        }
    }
    state.counters["relMSE"] = relmse(dst, frame.reference_view());
    return true;
}

void BM_CorrectScene(benchmark::State& state, const std::string& scene,
                     const std::string& preset_name) {
    // "NAME+deterministic": the preset with the thread-count-independent reduction.
    const std::string suffix = "+deterministic";
    const bool deterministic =
        preset_name.size() > suffix.size() &&
        preset_name.compare(preset_name.size() - suffix.size(), suffix.size(), suffix) == 0;
    Options options = *preset(
        deterministic ? preset_name.substr(0, preset_name.size() - suffix.size()) : preset_name);
    options.deterministic = deterministic;
    SceneFrame frame;
    Report report;
    if (!run_scene(state, scene, "128", false, options, frame, report)) return;
    for (const auto& [stage, seconds] : report.timings) state.counters[stage + " (s)"] = seconds;
    state.counters["total (s)"] = report.total_seconds;
    state.counters["relMSE denoised"] = frame.denoised_relmse();

    // Achieved rates of the two heavy stages, from the analytic FLOP counts above.
    const ParamLayout layout = ParamLayout::make(options.setting, frame.features());
    const double window_pixels = double(options.window) * options.window - 1;
    const int patches_per_step = std::min<int>(
        options.batch_size,
        int(patch_grid(frame.width, frame.height, options.patch_size, options.patch_stride)
                .size()));
    const double step_pixels = 2.0 * patches_per_step * options.patch_size * options.patch_size;
    const double steps = report.adam_steps;
    double combination_seconds = 0, network_seconds = 0;
    for (const auto& [stage, seconds] : report.timings) {
        if (stage.find("combination") != std::string::npos) combination_seconds += seconds;
        if (stage.find("network") != std::string::npos) network_seconds += seconds;
    }
    const double image_pixels = 2.0 * frame.width * frame.height;
    const double combination_flops =
        steps * step_pixels * window_pixels * combination_flops_per_neighbour(layout, true) +
        image_pixels * window_pixels * combination_flops_per_neighbour(layout, false);
    const int w = options.hidden_width, l = options.hidden_layers;
    const double m0 = 9.0 * report.network_inputs * (l > 0 ? w : report.network_outputs);
    const double m = l > 0 ? m0 + 9.0 * ((l - 1) * w * w + w * report.network_outputs) : m0;
    const double network_flops =
        steps * 2 * step_pixels * (2 * m + (m - m0)) + image_pixels * 2 * m;
    state.counters["combination GFLOP/s"] = combination_flops / combination_seconds * 1e-9;
    state.counters["network GFLOP/s"] = network_flops / network_seconds * 1e-9;
    state.counters["peak GFLOP/s"] = peak() * 1e-9;
    state.SetLabel(scene + " 128spp bilateral, " + preset_name);
}

// The paper preset's accuracy per scene, budget, denoiser and training seed, to compare with
// ../shared/data/TARGETS.md (benchmarks/accuracy_table.py averages the seeds).
void BM_Accuracy(benchmark::State& state, const std::string& scene, const std::string& spp,
                 bool nfor, int seed) {
    Options options = *preset("paper");
    options.seed = std::uint64_t(seed);
    SceneFrame frame;
    Report report;
    if (!run_scene(state, scene, spp, nfor, options, frame, report)) return;
    state.counters["relMSE denoised"] = frame.denoised_relmse();
    state.counters["relMSE noisy"] = frame.noisy_relmse();
    state.counters["total (s)"] = report.total_seconds;
}

// Training seeds per case in BM_Accuracy: $SSPC_ACCURACY_SEEDS, else the 3 the issue's
// criterion averages. More seeds tell the seed noise from a real difference.
int accuracy_seeds() {
    const char* env = std::getenv("SSPC_ACCURACY_SEEDS");
    const int n = env ? std::atoi(env) : 3;
    if (n < 1) {
        std::fprintf(stderr, "SSPC_ACCURACY_SEEDS=%s: needs a positive number of seeds\n", env);
        std::exit(2);
    }
    return n;
}

void register_scenes() {
    const int seeds = accuracy_seeds();
    for (const char* scene : {"cornell", "dof_monkeys", "glossy_interior", "volume"})
        for (const char* spp : {"128", "32"})
            for (bool nfor : {false, true})
                for (int seed = 0; seed < seeds; ++seed)
                    benchmark::RegisterBenchmark(
                        ("BM_Accuracy/" + std::string(scene) + "/" + spp + "/" +
                         (nfor ? "nfor" : "bilateral") + "/seed:" + std::to_string(seed))
                            .c_str(),
                        [=](benchmark::State& s) { BM_Accuracy(s, scene, spp, nfor, seed); })
                        ->Iterations(1)
                        ->Unit(benchmark::kSecond)
                        ->UseRealTime();
    for (const char* scene : {"cornell", "dof_monkeys", "glossy_interior", "volume"})
        for (const char* p : {"paper", "paper+deterministic", "balanced", "fast"})
            benchmark::RegisterBenchmark(
                ("BM_CorrectScene/" + std::string(scene) + "/" + p).c_str(),
                [scene, p](benchmark::State& s) { BM_CorrectScene(s, scene, p); })
                ->Iterations(1)
                ->Unit(benchmark::kSecond)
                ->UseRealTime();
}

}  // namespace
}  // namespace sspc::bench

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i)
        if (std::strcmp(argv[i], "--help") == 0) std::fputs(sspc::bench::kFormulas, stdout);
    sspc::bench::register_scenes();
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    std::fprintf(stderr, "FP32 peak (FMA kernel, %d threads, %s): %.1f GFLOP/s\n",
                 omp_get_max_threads(), sspc::bench::peak_flops_target(),
                 sspc::bench::peak() * 1e-9);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
