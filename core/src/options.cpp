#include <string>

#include "sspc/options.hpp"

namespace sspc {

namespace {

struct PresetEntry {
    const char* name;
    const char* description;
    Options (*make)();
};

// Chosen from the trade study in benchmarks/RESULTS.md.
// Both train on a patch grid of stride 128 (a quarter of the paper's patches per epoch):
// on the data of benchmarks/RESULTS.md that costs little accuracy, and fewer epochs over
// fewer patches also overfit the noisy targets less at low sample counts.
Options fast_options() {
    Options o;
    o.preset = "fast";
    o.epochs = 5;
    o.window = 11;
    o.hidden_layers = 4;
    o.patch_stride = 128;
    return o;
}
Options balanced_options() {
    Options o;
    o.preset = "balanced";
    o.window = 13;
    o.patch_stride = 128;
    return o;
}
Options paper_options() { return Options{}; }

const PresetEntry kPresets[] = {
    {"fast", "5 epochs, 11x11 window, 4 hidden layers, patch stride 128: a quick correction",
     fast_options},
    {"balanced", "20 epochs, 13x13 window, patch stride 128: near paper's accuracy, ~4x faster",
     balanced_options},
    {"paper", "every official default (20 epochs, 19x19 window, 8x16 network)", paper_options},
};

}  // namespace

std::vector<std::string> preset_names() {
    std::vector<std::string> names;
    for (const PresetEntry& p : kPresets) names.push_back(p.name);
    return names;
}

std::string preset_description(std::string_view name) {
    for (const PresetEntry& p : kPresets)
        if (name == p.name) return p.description;
    return {};
}

std::optional<Options> preset(std::string_view name) {
    for (const PresetEntry& p : kPresets)
        if (name == p.name) return p.make();
    return std::nullopt;
}

char setting_name(Setting s) { return char('A' + int(s)); }

std::optional<Setting> parse_setting(std::string_view name) {
    if (name.size() != 1) return std::nullopt;
    const char c = char(name[0] & ~0x20);  // upper case
    if (c < 'A' || c > 'D') return std::nullopt;
    return Setting(c - 'A');
}

std::string validate(const Options& o) {
    auto bad = [](const char* what, const char* rule, long long got) {
        return std::string(what) + " " + rule + " (got " + std::to_string(got) + ")";
    };
    if (o.window < 1 || o.window % 2 == 0) return bad("window", "must be odd and >= 1", o.window);
    if (o.window > 63) return bad("window", "must be <= 63", o.window);
    if (o.epochs < 0) return bad("epochs", "must be >= 0", o.epochs);
    if (o.patch_size < 8 || o.patch_size > 1024)
        return bad("patch_size", "must be in [8, 1024]", o.patch_size);
    if (o.patch_stride < 1) return bad("patch_stride", "must be >= 1", o.patch_stride);
    if (o.batch_size < 1) return bad("batch_size", "must be >= 1", o.batch_size);
    if (o.hidden_layers < 0 || o.hidden_layers > 64)
        return bad("hidden_layers", "must be in [0, 64]", o.hidden_layers);
    if (o.hidden_width < 1 || o.hidden_width > 256)
        return bad("hidden_width", "must be in [1, 256]", o.hidden_width);
    if (o.threads < 0) return bad("threads", "must be >= 0", o.threads);
    if (!(o.learning_rate_scale >= 0.0f) || o.learning_rate_scale > 1e3f)
        return "learning_rate_scale must be in [0, 1000]";
    return {};
}

}  // namespace sspc
