#include "command_line.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <string_view>

#include "sspc/sspc.hpp"

namespace sspc::cli {

namespace {

template <class Int>
bool parse_integer(std::string_view text, Int& out) {
    if (text.empty()) return false;
    const char* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data(), end, out);
    return ec == std::errc() && ptr == end;
}

bool parse_float(const std::string& text, float& out) {
    if (text.empty()) return false;
    char* end = nullptr;
    out = std::strtof(text.c_str(), &end);
    return end == text.c_str() + text.size() && std::isfinite(out);
}

std::string preset_list() {
    std::string s;
    for (const std::string& n : sspc::preset_names()) s += (s.empty() ? "" : "|") + n;
    return s;
}

// Option overrides, applied over the preset once every argument is read.
struct Overrides {
    std::vector<std::function<void(sspc::Options&)>> edits;
};

}  // namespace

std::vector<std::string> CommandLine::input_files() const {
    std::vector<std::string> files = seeds;
    for (const SeparateFiles* s : {&a, &b})
        for (const std::string* f :
             {&s->noisy, &s->denoised, &s->albedo, &s->normal, &s->visibility, &s->depth})
            if (!f->empty()) files.push_back(*f);
    if (!reference.empty()) files.push_back(reference);
    return files;
}

bool parse_command_line(int argc, const char* const* argv, CommandLine& out, std::string& error) {
    CommandLine cl;
    Overrides overrides;

    // Options taking a value: where the value goes.
    std::map<std::string, std::string*> strings = {
        {"-o", &cl.output},
        {"--output", &cl.output},
        {"--preset", &cl.preset},
        {"--noisy-pass", &cl.noisy_pass},
        {"--denoised-pass", &cl.denoised_pass},
        {"--visibility-pass", &cl.visibility_pass},
        {"--view-layer", &cl.view_layer},
        {"--reference", &cl.reference},
        {"--report", &cl.report},
        {"--colorspace", &cl.colorspace},
        {"--preview", &cl.preview},
        {"--preview-display", &cl.preview_display},
        {"--preview-view", &cl.preview_view},
    };
    for (auto [suffix, files] : {std::pair{"a", &cl.a}, std::pair{"b", &cl.b}}) {
        const std::string s = std::string("-") + suffix;
        strings["--noisy" + s] = &files->noisy;
        strings["--denoised" + s] = &files->denoised;
        strings["--albedo" + s] = &files->albedo;
        strings["--normal" + s] = &files->normal;
        strings["--visibility" + s] = &files->visibility;
        strings["--depth" + s] = &files->depth;
    }
    std::map<std::string, int sspc::Options::*> ints = {
        {"--epochs", &sspc::Options::epochs},
        {"--window", &sspc::Options::window},
        {"--hidden-layers", &sspc::Options::hidden_layers},
        {"--hidden-width", &sspc::Options::hidden_width},
        {"--patch-size", &sspc::Options::patch_size},
        {"--patch-stride", &sspc::Options::patch_stride},
        {"--batch-size", &sspc::Options::batch_size},
        {"--early-stopping", &sspc::Options::early_stopping_patience},
        {"--safety-tile", &sspc::Options::safety_tile},
    };
    // Switches that set one engine option.
    const std::map<std::string, std::function<void(sspc::Options&)>> switches = {
        {"--deterministic", [](sspc::Options& o) { o.deterministic = true; }},
        {"--no-warmup", [](sspc::Options& o) { o.warmup_step = false; }},
        {"--held-out", [](sspc::Options& o) { o.held_out = true; }},
        {"--safety-net", [](sspc::Options& o) { o.safety_net = true; }},
        {"--no-safety-net", [](sspc::Options& o) { o.safety_net = false; }},
        {"--no-refit", [](sspc::Options& o) { o.refit = false; }},
        {"--no-albedo", [](sspc::Options& o) { o.use_albedo = false; }},
        {"--no-normal", [](sspc::Options& o) { o.use_normal = false; }},
        {"--no-visibility", [](sspc::Options& o) { o.use_visibility = false; }},
    };
    std::map<std::string, bool*> flags = {
        {"-v", &cl.verbose},
        {"--verbose", &cl.verbose},
        {"-q", &cl.quiet},
        {"--quiet", &cl.quiet},
        {"-h", &cl.help},
        {"--help", &cl.help},
        {"--version", &cl.version},
        {"--use-depth", &cl.use_depth},
        {"--replace-combined", &cl.replace_combined},
        {"--overwrite-input", &cl.overwrite_input},
    };
    const std::vector<std::string> value_options = {"--threads",     "--setting",
                                                    "--seed",        "--learning-rate-scale",
                                                    "--time-budget", "--max-pixels"};

    bool only_positional = false;
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (only_positional || arg.size() < 2 || arg[0] != '-') {
            cl.seeds.push_back(arg);
            continue;
        }
        if (arg == "--") {
            only_positional = true;
            continue;
        }
        std::optional<std::string> inline_value;
        if (const size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
            inline_value = arg.substr(eq + 1);
            arg.resize(eq);
        }
        const bool takes_value =
            strings.count(arg) || ints.count(arg) ||
            std::find(value_options.begin(), value_options.end(), arg) != value_options.end();
        if (!takes_value) {
            if (auto sw = switches.find(arg); sw != switches.end()) {
                overrides.edits.push_back(sw->second);
            } else if (auto f = flags.find(arg); f != flags.end()) {
                *f->second = true;
            } else {
                error = "unknown option '" + arg + "' (see sspc --help)";
                return false;
            }
            if (inline_value) {
                error = arg + " takes no value";
                return false;
            }
            continue;
        }
        std::string value;
        if (inline_value) {
            value = *inline_value;
        } else if (i + 1 < argc) {
            value = argv[++i];
        } else {
            error = arg + " needs a value";
            return false;
        }
        if (auto s = strings.find(arg); s != strings.end()) {
            if (value.empty()) {
                error = arg + " needs a non-empty value";
                return false;
            }
            *s->second = value;
        } else if (auto n = ints.find(arg); n != ints.end()) {
            int v = 0;
            if (!parse_integer(value, v)) {
                error = arg + " needs a whole number (got '" + value + "')";
                return false;
            }
            overrides.edits.push_back([member = n->second, v](sspc::Options& o) { o.*member = v; });
        } else if (arg == "--threads") {
            if (!parse_integer(value, cl.threads) || cl.threads < 0) {
                error = "--threads needs a whole number >= 0 (got '" + value + "')";
                return false;
            }
        } else if (arg == "--max-pixels") {
            if (!parse_integer(value, cl.max_pixels) || cl.max_pixels < 1) {
                error = "--max-pixels needs a whole number >= 1 (got '" + value + "')";
                return false;
            }
        } else if (arg == "--setting") {
            const std::optional<sspc::Setting> s = sspc::parse_setting(value);
            if (!s) {
                error = "--setting needs A, B, C or D (got '" + value + "')";
                return false;
            }
            overrides.edits.push_back([s = *s](sspc::Options& o) { o.setting = s; });
        } else if (arg == "--seed") {
            std::uint64_t seed = 0;
            if (!parse_integer(value, seed)) {
                error = "--seed needs a whole number >= 0 (got '" + value + "')";
                return false;
            }
            overrides.edits.push_back([seed](sspc::Options& o) { o.seed = seed; });
        } else if (arg == "--learning-rate-scale") {
            float scale = 0;
            if (!parse_float(value, scale)) {
                error = "--learning-rate-scale needs a number (got '" + value + "')";
                return false;
            }
            overrides.edits.push_back([scale](sspc::Options& o) { o.learning_rate_scale = scale; });
        } else if (arg == "--time-budget") {
            float seconds = 0;
            if (!parse_float(value, seconds) || seconds < 0) {
                error = "--time-budget needs a number of seconds >= 0 (got '" + value + "')";
                return false;
            }
            overrides.edits.push_back([seconds](sspc::Options& o) { o.time_budget = seconds; });
        }
    }
    if (cl.help || cl.version) {
        out = std::move(cl);
        return true;
    }

    const std::optional<sspc::Options> preset = sspc::preset(cl.preset);
    if (!preset) {
        error = "unknown preset '" + cl.preset + "' (have: " + preset_list() + ")";
        return false;
    }
    cl.options = *preset;
    for (const auto& edit : overrides.edits) edit(cl.options);
    cl.options.threads = cl.threads;
    if (std::string problem = sspc::validate(cl.options); !problem.empty()) {
        error = "bad option: " + problem;
        return false;
    }
    if (cl.verbose && cl.quiet) {
        error = "-v and -q contradict each other";
        return false;
    }
    out = std::move(cl);
    return true;
}

std::string usage_text() {
    std::string presets;
    for (const std::string& n : sspc::preset_names())
        presets += "                          " + n + ": " + sspc::preset_description(n) + "\n";
    return std::string("sspc ") + sspc::version() +
           " -- self-supervised post-correction of denoised Monte Carlo renders\n"
           "(Back et al., SIGGRAPH 2022)\n"
           "\n"
           "Usage: sspc SEED_A.exr SEED_B.exr -o OUT.exr [options]\n"
           "       sspc --noisy-a F --denoised-a F ... --noisy-b F ... -o OUT.exr [options]\n"
           "\n"
           "SEED_A and SEED_B are the same frame rendered twice with different seeds, each with\n"
           "half the samples, as Blender multilayer EXRs. OUT.exr holds every channel and\n"
           "attribute of SEED_A plus the corrected image as the pass <ViewLayer>.SSPC.\n"
           "\n"
           "General:\n"
           "  -o, --output FILE       the output EXR (written atomically)\n"
           "  --threads N             worker threads (default 0: all cores)\n"
           "  -v, --verbose           say which passes are used, timings\n"
           "  -q, --quiet             no progress bar, no notes (errors only)\n"
           "  --max-pixels N          refuse inputs whose data window holds more pixels\n"
           "                          (default " +
           std::to_string(oiio::kDefaultMaxPixels) +
           ", 16384x16384)\n"
           "  -h, --help              this text;  --version: the version\n"
           "\n"
           "Correction:\n"
           "  --preset NAME           starting options (default paper):\n" +
           presets +
           "  --epochs N  --window N  --setting A|B|C|D  --seed N  --deterministic\n"
           "  --hidden-layers N  --hidden-width N  --patch-size N  --patch-stride N\n"
           "  --batch-size N  --learning-rate-scale X  --no-warmup\n"
           "                          override single options of the preset\n"
           "  --no-albedo  --no-normal  --no-visibility\n"
           "                          leave a feature out of the model\n"
           "  --held-out              train two networks on a checkerboard of patch-size\n"
           "                          tiles, each correcting the tiles it never saw\n"
           "  --early-stopping N      with --held-out: stop after N epochs without a lower\n"
           "                          held-out error estimate (0: never)\n"
           "  --safety-net, --no-safety-net\n"
           "                          blend tiles back to the denoised image where that lowers\n"
           "                          the estimated error (on in auto)\n"
           "  --safety-tile N         the safety net's tile side (default 16)\n"
           "  --no-refit              auto: output the held-out networks' correction rather\n"
           "                          than the chosen model refitted on every tile\n"
           "  --time-budget SECONDS   auto: try further models only while time is left\n"
           "Every run prints reference-free error estimates (each half against the other\n"
           "half's noisy image): relMSE of a half-budget image, for comparing, not measuring.\n"
           "\n"
           "Passes (Blender multilayer names <ViewLayer>.<Pass>.<R|G|B|A|X|Y|Z>):\n"
           "  --view-layer NAME|all   the view layer to correct (default: the first)\n"
           "  --noisy-pass NAME       default: 'Noisy Image' if present, else 'Combined'\n"
           "  --denoised-pass NAME    default: 'Combined' if 'Noisy Image' is present,\n"
           "                          else 'Composite.Combined'\n"
           "  --visibility-pass NAME  use a visibility feature, e.g. AO (default: none)\n"
           "  --use-depth             use 'Denoising Depth' as a network input (default: off)\n"
           "                          ('Denoising Albedo' and 'Denoising Normal' are required)\n"
           "  --noisy-a F  --denoised-a F  --albedo-a F  --normal-a F  --visibility-a F\n"
           "  --depth-a F  and the same with -b: take that buffer of seed A/B from a separate\n"
           "                          file (R G B / X Y Z / first channel) instead\n"
           "\n"
           "Output:\n"
           "  --replace-combined      also write the result into <ViewLayer>.Combined, keeping\n"
           "                          the original as <ViewLayer>.Denoised (or as\n"
           "                          <ViewLayer>.Noisy Image when Combined was the noisy image)\n"
           "  --overwrite-input       allow -o to name an input file\n"
           "  --reference REF.exr     print relMSE, PSNR, SMAPE of noisy (yA+yB)/2, denoised\n"
           "                          (zA+zB)/2 and corrected against <ViewLayer>.Combined\n"
           "  --report FILE.json      write the engine's report and the metrics\n"
           "  --colorspace NAME       the inputs' OpenColorIO colour space (converted to\n"
           "                          scene-linear and back; config: $OCIO or Blender's)\n"
           "  --preview PNG           noisy | denoised | corrected | reference, side by side\n"
           "  --preview-display D --preview-view V   the view transform (default: config's)\n"
           "\n"
           "Exit status: 0 on success, 1 on errors, 2 on usage errors, 130 when interrupted.\n";
}

}  // namespace sspc::cli
