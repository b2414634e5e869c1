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
// Candidates are trained held out on 64² tiles (a quarter of the paper's pixels per epoch,
// more Adam steps with batches of 4), stopped early by the held-out estimate and scored
// without a reference; the chosen model is then refitted on every tile. Chosen on
// ../shared/data (RESULTS.md): 64² tiles beat 128² ones at the same cost; patience 2 was no
// faster than 3 and lost accuracy on the depth-of-field frames; the refit is better than the
// held-out networks' output on all 16 frames (each held-out network sees half the tiles).
Options auto_options() {
    Options o;
    o.preset = "auto";
    o.auto_select = true;
    o.held_out = true;
    o.patch_size = 64;
    o.batch_size = 4;
    o.epochs = 20;
    o.early_stopping_patience = 3;
    o.warmup_step = false;
    o.window = 13;
    o.safety_net = true;
    o.refit = true;
    return o;
}

const PresetEntry kPresets[] = {
    {"fast", "5 epochs, 11x11 window, 4 hidden layers, patch stride 128: a quick correction",
     fast_options},
    {"balanced", "20 epochs, 13x13 window, patch stride 128: near paper's accuracy, ~4x faster",
     balanced_options},
    {"paper", "every official default (20 epochs, 19x19 window, 8x16 network)", paper_options},
    {"auto",
     "per frame, picks features, window and network size by a reference-free held-out error "
     "estimate, refits that model on the whole frame and blends back to the denoised image "
     "where the correction is estimated worse",
     auto_options},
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
    if (o.early_stopping_patience < 0)
        return bad("early_stopping_patience", "must be >= 0", o.early_stopping_patience);
    if (o.early_stopping_patience > 0 && !o.held_out)
        return "early_stopping_patience needs held_out (it watches the held-out estimate)";
    if (o.auto_select && !o.held_out)
        return "auto_select needs held_out (it compares held-out estimates)";
    if (o.refit && !o.auto_select) return "refit needs auto_select (it refits the chosen model)";
    if (o.safety_tile < 1 || o.safety_tile > 1024)
        return bad("safety_tile", "must be in [1, 1024]", o.safety_tile);
    if (!(o.time_budget >= 0.0)) return "time_budget must be >= 0 seconds";
    return {};
}

}  // namespace sspc
