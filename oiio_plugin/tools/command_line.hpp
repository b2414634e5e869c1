// The `sspc` command's arguments: what they mean and how they are parsed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sspc/oiio/image_size_limit.hpp"
#include "sspc/options.hpp"

namespace sspc::cli {

/// Separate single-layer files for the buffers of one seed; empty: take it from the seed file.
struct SeparateFiles {
    std::string noisy, denoised, albedo, normal, visibility, depth;
};

/// Everything the command line says.
struct CommandLine {
    std::vector<std::string> seeds;  ///< SEED_A.exr SEED_B.exr (or none with separate files)
    std::string output;              ///< -o
    std::string preset = "paper";    ///< --preset
    sspc::Options options;           ///< the preset with every override applied
    int threads = 0;                 ///< --threads (0: all cores)
    std::int64_t max_pixels = oiio::kDefaultMaxPixels;  ///< --max-pixels: larger inputs refused
    bool verbose = false;                               ///< -v
    bool quiet = false;                                 ///< -q
    bool help = false;                                  ///< --help
    bool version = false;                               ///< --version

    std::string noisy_pass, denoised_pass, visibility_pass;  ///< pass overrides
    std::string view_layer;  ///< --view-layer: "" (the first), a name, or "all"
    bool use_depth = false;  ///< --use-depth
    SeparateFiles a, b;      ///< --noisy-a ... --depth-b

    bool replace_combined = false;  ///< --replace-combined
    bool overwrite_input = false;   ///< --overwrite-input
    std::string reference;          ///< --reference REF.exr
    std::string report;             ///< --report FILE.json
    std::string colorspace;         ///< --colorspace NAME (OpenColorIO)
    std::string preview;            ///< --preview PNG
    std::string preview_display;    ///< --preview-display (default: the config's)
    std::string preview_view;       ///< --preview-view (default: the display's)

    /// Every input file named (seeds, separate files, reference), for the overwrite check.
    std::vector<std::string> input_files() const;
};

/// Parses argv into `out`. Returns false with a message in `error` naming the bad argument
/// ("--epochs needs a number (got 'x')"); options are applied over the preset in any order.
bool parse_command_line(int argc, const char* const* argv, CommandLine& out, std::string& error);

/// The --help text.
std::string usage_text();

}  // namespace sspc::cli
