// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target over the way the sspc command reads a frame: the input bytes are a seed EXR,
// taken through the same calls in the same order as run_sspc() (sspc_command.cpp) up to the
// correction: header checks, the bit-exact base image, view layers and Blender pass
// resolution, every pass loaded and checked, then post_correct()'s conversion and validation,
// cancelled at its first progress report so that no training runs. Any crash, sanitizer report
// or uncaught exception is a bug; an error message is the expected outcome for bad bytes.
//
// Built by scripts/fuzz.sh (clang, -DSSPC_BUILD_FUZZERS=ON); not part of CI.
#include <unistd.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "file_request.hpp"
#include "frame_inputs.hpp"
#include "native_image.hpp"
#include "sspc/exr/blender_passes.hpp"
#include "sspc/exr/pass_correction.hpp"
#include "sspc/sspc.hpp"

namespace {

// Far below the command's default: a mutated header may declare any size, and the point is
// the parsing, not allocating gigabytes (which libFuzzer would report as out-of-memory).
constexpr std::int64_t kMaxPixels = std::int64_t(1) << 16;

std::string g_seed_path;

bool write_file(const std::string& path, const std::uint8_t* data, size_t size) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    const bool ok = std::fwrite(data, 1, size, f) == size;
    return std::fclose(f) == 0 && ok;
}

// The request of one reading: both seeds are the fuzzed file.
sspc::file_route::FileRequest request(bool with_visibility_and_depth) {
    sspc::file_route::FileRequest r;
    r.seeds = {g_seed_path, g_seed_path};
    r.max_pixels = kMaxPixels;
    r.options = *sspc::preset("fast");
    r.options.threads = 1;
    r.options.allow_dependent_halves = true;  // both seeds are the one fuzzed file
    if (with_visibility_and_depth) {
        r.visibility_pass = "AO";
        r.options.use_depth = true;
    }
    return r;
}

// run_sspc()'s reading of the seeds, as far as the first progress report of the correction.
void read_frame(const sspc::file_route::FileRequest& r) {
    std::string error;
    std::array<sspc::exr::FileParts, 2> seeds;
    for (size_t h = 0; h < 2; ++h)
        if (!sspc::exr::read_file_parts(r.seeds[h], r.max_pixels, seeds[h], error)) return;
    sspc::file_route::NativeImage base;
    if (!sspc::file_route::read_native_image(r.seeds[0], r.max_pixels, base, error)) return;
    if (!sspc::exr::window_mismatch(seeds[1].window, r.seeds[1], base.file.window, r.seeds[0])
             .empty())
        return;
    std::vector<std::string> layers = sspc::exr::view_layers(seeds[0].channel_names);
    if (layers.size() > 4) layers.resize(4);  // a header can name thousands
    for (const std::string& layer : layers) {
        sspc::file_route::LayerInputs inputs;
        if (!sspc::file_route::load_layer_inputs(r, seeds, layer, base.file.window, r.seeds[0],
                                                 inputs, error))
            continue;
        sspc::exr::PassImage corrected;
        sspc::exr::correct_passes(
            inputs.half(sspc::Half::A), inputs.half(sspc::Half::B), r.options, nullptr,
            [](float, std::string_view) { return false; }, corrected, error);
    }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    // One file per fuzzing process (-jobs/-workers run several), in memory where possible.
    const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm")
                                          ? "/dev/shm"
                                          : std::filesystem::temp_directory_path();
    g_seed_path = (dir / ("sspc_fuzz_" + std::to_string(getpid()) + ".exr")).string();
    std::atexit([] { std::remove(g_seed_path.c_str()); });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
    if (!write_file(g_seed_path, data, size)) return 0;
    read_frame(request(false));
    read_frame(request(true));
    return 0;
}
