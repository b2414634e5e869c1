// SPDX-License-Identifier: GPL-3.0-or-later
#include <cmath>
#include <string>

#include "sspc/option_table.hpp"
#include "sspc/options.hpp"

namespace sspc {

namespace {

struct PresetEntry {
    const char* name;
    const char* description;
    Options (*make)();
};

// Chosen from the trade study in benchmarks/RESULTS.md. Both train on a patch grid of stride
// 128 (a quarter of the paper's patches per epoch), which costs little accuracy there, and
// fewer epochs over fewer patches also overfit the noisy targets less at low sample counts.
// Both keep the safety net: without it they made frames they were not tuned on worse than
// the denoised input (RESULTS.md, "The safety net against an OIDN input").
Options fast_options() {
    Options o;
    o.preset = "fast";
    o.epochs = 5;
    o.window = 11;
    o.hidden_layers = 4;
    o.patch_stride = 128;
    o.safety_net = true;
    return o;
}
Options balanced_options() {
    Options o;
    o.preset = "balanced";
    o.window = 13;
    o.patch_stride = 128;
    o.safety_net = true;
    return o;
}
Options paper_options() { return Options{}; }
// Candidates are trained held out on 64² tiles (a quarter of the paper's pixels per epoch,
// more Adam steps with batches of 4), stopped early by the held-out estimate and scored
// without a reference; the chosen model is then refitted on every tile (each held-out
// network saw half the tiles). The tile size, the patience and the refit were chosen on
// ../shared/data (RESULTS.md, "The auto preset").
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
    {"fast",
     "5 epochs, 11x11 window, 4 hidden layers, patch stride 128, safety net: a quick "
     "correction",
     fast_options},
    {"balanced",
     "20 epochs, 13x13 window, patch stride 128, safety net: near paper's accuracy, ~4x "
     "faster",
     balanced_options},
    {"paper",
     "every official default (20 epochs, 19x19 window, 8x16 network, no safety net: can be "
     "worse than the denoised input, as the official algorithm)",
     paper_options},
    {"auto",
     "per frame, picks features, window and network size by a reference-free held-out error "
     "estimate, refits that model on the whole frame and blends back to the denoised image "
     "where the correction is estimated worse",
     auto_options},
};

}  // namespace

bool uses(const Options& o, BufferKind kind) {
    switch (kind) {
        case BufferKind::Albedo:
            return o.use_albedo;
        case BufferKind::Normal:
            return o.use_normal;
        case BufferKind::Visibility:
            return o.use_visibility;
        case BufferKind::Depth:
            return o.use_depth;
        default:
            return true;
    }
}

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
    // The ranges of the option table first, then the rules that tie options together.
    for (const OptionInfo& info : option_table()) {
        if (info.type != OptionType::Int && info.type != OptionType::Real) continue;
        const OptionValue v = get_option(o, info);
        const double x =
            info.type == OptionType::Int ? double(std::get<long long>(v)) : std::get<double>(v);
        if (x >= info.min && x <= info.max) continue;  // false for NaN
        const std::string got = " (got " + option_value_text(v) + ")";
        if (std::isinf(info.max))
            return std::string(info.name) + " must be >= " + option_value_text(info.min) + got;
        return std::string(info.name) + " must be in [" + option_value_text(info.min) + ", " +
               option_value_text(info.max) + "]" + got;
    }
    if (o.window % 2 == 0) return "window must be odd (got " + std::to_string(o.window) + ")";
    if (o.early_stopping_patience > 0 && !o.held_out)
        return "early_stopping_patience needs held_out (it watches the held-out estimate)";
    if (o.auto_select && !o.held_out)
        return "auto_select needs held_out (it compares held-out estimates)";
    if (o.refit && !o.auto_select) return "refit needs auto_select (it refits the chosen model)";
    return {};
}

}  // namespace sspc
