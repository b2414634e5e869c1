// SPDX-License-Identifier: GPL-3.0-or-later
#include "sspc/option_table.hpp"

#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace sspc {

namespace {

using Member = std::variant<bool Options::*, int Options::*, std::uint64_t Options::*,
                            float Options::*, double Options::*, Setting Options::*>;

constexpr OptionType type_of(const Member& m) {
    constexpr OptionType kTypes[] = {OptionType::Bool, OptionType::Int,  OptionType::Seed,
                                     OptionType::Real, OptionType::Real, OptionType::Setting};
    return kTypes[m.index()];
}

struct Row {
    OptionInfo info;
    Member member;
};

constexpr double kNoMax = std::numeric_limits<double>::infinity();

Row row(std::string_view name, Member member, double min, double max, std::string_view doc) {
    return {{name, type_of(member), min, max, doc}, member};
}

// Adding an option: a member of Options (its default) and one row here, in the same order.
const std::vector<Row>& rows() {
    static const std::vector<Row> kRows = {
        row("setting", &Options::setting, 0, 0,
            "combination function A..D (D: the paper's Eq. 2 with cross-bilateral weights; A: "
            "Eq. 1 without weights; B: Eq. 1 with weights; C: Eq. 2 without weights)"),
        row("window", &Options::window, 1, 63, "combination window side in pixels, odd"),
        row("epochs", &Options::epochs, 0, kNoMax, "passes over the shuffled patch list"),
        row("patch_size", &Options::patch_size, 8, 1024, "training patch side in pixels"),
        row("patch_stride", &Options::patch_stride, 1, kNoMax,
            "spacing of the training patch grid in pixels"),
        row("batch_size", &Options::batch_size, 1, kNoMax, "patches per Adam step"),
        row("hidden_layers", &Options::hidden_layers, 0, 64,
            "3x3 conv + ReLU layers before the output conv"),
        row("hidden_width", &Options::hidden_width, 1, 256,
            "filters per hidden layer (multiples of 8 are fastest; 16: the paper)"),
        row("warmup_step", &Options::warmup_step, 0, 0,
            "the official script's extra first Adam step on random patches"),
        row("warmup_patches", &Options::warmup_patches, 1, kNoMax,
            "patches of the warm-up step (at most batch_size)"),
        row("learning_rate_scale", &Options::learning_rate_scale, 0, 1000,
            "lr = scale * sqrt(mean((yA - yB)^2 / 4))"),
        row("seed", &Options::seed, 0, 0,
            "seed of the network initialisation and the patch shuffling"),
        row("threads", &Options::threads, 0, kNoMax, "worker threads (0: all cores)"),
        row("deterministic", &Options::deterministic, 0, 0,
            "the same bits whatever the thread count (weight gradients image by image, summed "
            "in a fixed order; slower only where the threads do not divide a network pass's "
            "images)"),
        row("use_albedo", &Options::use_albedo, 0, 0, "use the albedo buffers (Denoising Albedo)"),
        row("use_normal", &Options::use_normal, 0, 0, "use the normal buffers (Denoising Normal)"),
        row("use_visibility", &Options::use_visibility, 0, 0,
            "use the visibility buffers when given (e.g. AO)"),
        row("use_depth", &Options::use_depth, 0, 0,
            "use the depth buffers (Denoising Depth) as a network input"),
        row("held_out", &Options::held_out, 0, 0,
            "train two networks on a checkerboard of patch-size tiles, each correcting the "
            "tiles it never saw (unbiased error estimates)"),
        row("early_stopping_patience", &Options::early_stopping_patience, 0, kNoMax,
            "with held_out: stop after this many epochs without a lower held-out estimate "
            "(0: never)"),
        row("safety_net", &Options::safety_net, 0, 0,
            "blend each tile back towards the denoised image where that lowers the estimated "
            "error, and the whole frame where the correction is not estimated clearly better"),
        row("safety_tile", &Options::safety_tile, 1, 1024, "tile side of the safety net"),
        row("auto_select", &Options::auto_select, 0, 0,
            "choose window, network size and features per frame by the held-out estimate"),
        row("refit", &Options::refit, 0, 0,
            "with auto_select: train the chosen model again on every tile and output that"),
        row("time_budget", &Options::time_budget, 0, kNoMax,
            "seconds auto_select may spend (0: no limit)"),
        row("allow_dependent_halves", &Options::allow_dependent_halves, 0, 0,
            "correct even when the two halves are the same image (for experiments: the "
            "result and the estimates are then meaningless)"),
        row("warm_start_epochs", &Options::warm_start_epochs, 0, kNoMax,
            "epochs of a frame that starts from the previous frame's network (animation)"),
        row("temporal_history", &Options::temporal_history, 0, 0,
            "in a warm-started frame, blend each tile towards the previous frame's output moved "
            "along the motion pass where that lowers the estimated error (needs motion, depth)"),
        row("memory_budget", &Options::memory_budget, 0, kNoMax,
            "MiB the correction may allocate beyond its inputs; the network infers large frames "
            "in slabs of rows sized to what the frame's own buffers leave of it (0: the whole "
            "frame at once)"),
    };
    return kRows;
}

const Row& row_of(const OptionInfo& info) { return rows()[size_t(&info - option_table().data())]; }

// The shortest decimal that reads back as `v` in float precision, as a double.
double shortest_double(float v) {
    char text[32];
    const auto [end, ec] = std::to_chars(text, text + sizeof text - 1, v);
    *end = '\0';
    return std::strtod(text, nullptr);
}

}  // namespace

std::span<const OptionInfo> option_table() {
    static const std::vector<OptionInfo> kInfos = [] {
        std::vector<OptionInfo> infos;
        for (const Row& r : rows()) infos.push_back(r.info);
        return infos;
    }();
    return kInfos;
}

const OptionInfo* find_option(std::string_view name) {
    for (const OptionInfo& info : option_table())
        if (info.name == name) return &info;
    return nullptr;
}

OptionValue get_option(const Options& o, const OptionInfo& info) {
    return std::visit(
        [&](auto member) -> OptionValue {
            const auto& v = o.*member;
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::uint64_t> ||
                          std::is_same_v<T, double>)
                return v;
            else if constexpr (std::is_same_v<T, int>)
                return (long long)v;
            else if constexpr (std::is_same_v<T, float>)
                return shortest_double(v);
            else
                return std::string(1, setting_name(v));
        },
        row_of(info).member);
}

std::string set_option(Options& o, const OptionInfo& info, const OptionValue& value) {
    const long long* whole = std::get_if<long long>(&value);
    return std::visit(
        [&](auto member) -> std::string {
            auto& v = o.*member;
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, bool>) {
                if (!std::holds_alternative<bool>(value)) return "needs true or false";
                v = std::get<bool>(value);
            } else if constexpr (std::is_same_v<T, int>) {
                if (!whole) return "needs a whole number";
                if (*whole < INT_MIN || *whole > INT_MAX)
                    return "is out of range (got " + std::to_string(*whole) + ")";
                v = int(*whole);
            } else if constexpr (std::is_same_v<T, std::uint64_t>) {
                if (whole && *whole < 0) return "must be >= 0 (got " + std::to_string(*whole) + ")";
                if (!whole && !std::holds_alternative<std::uint64_t>(value))
                    return "needs a whole number >= 0";
                v = whole ? std::uint64_t(*whole) : std::get<std::uint64_t>(value);
            } else if constexpr (std::is_same_v<T, float> || std::is_same_v<T, double>) {
                const double* real = std::get_if<double>(&value);
                if (!real && !whole) return "needs a number";
                v = T(real ? *real : double(*whole));
            } else {
                const std::string* text = std::get_if<std::string>(&value);
                const std::optional<Setting> s = text ? parse_setting(*text) : std::nullopt;
                if (!s) return "must be A, B, C or D" + (text ? " (got '" + *text + "')" : "");
                v = *s;
            }
            return {};
        },
        row_of(info).member);
}

std::string set_option_text(Options& o, const OptionInfo& info, std::string_view text) {
    const std::string quoted = " (got '" + std::string(text) + "')";
    const char* end = text.data() + text.size();
    switch (info.type) {
        case OptionType::Bool:
            if (text == "true" || text == "1") return set_option(o, info, true);
            if (text == "false" || text == "0") return set_option(o, info, false);
            return "needs true or false" + quoted;
        case OptionType::Int: {
            long long v = 0;
            const auto [ptr, ec] = std::from_chars(text.data(), end, v);
            if (text.empty() || ec != std::errc() || ptr != end)
                return "needs a whole number" + quoted;
            return set_option(o, info, v);
        }
        case OptionType::Seed: {
            std::uint64_t v = 0;
            const auto [ptr, ec] = std::from_chars(text.data(), end, v);
            if (text.empty() || ec != std::errc() || ptr != end)
                return "needs a whole number >= 0" + quoted;
            return set_option(o, info, v);
        }
        case OptionType::Real: {
            const std::string copy(text);
            char* stop = nullptr;
            const double v = std::strtod(copy.c_str(), &stop);
            if (copy.empty() || stop != copy.c_str() + copy.size() || !std::isfinite(v))
                return "needs a number" + quoted;
            return set_option(o, info, v);
        }
        case OptionType::Setting:
            return set_option(o, info, std::string(text));
    }
    return "has an unknown type";
}

std::string option_value_text(const OptionValue& value) {
    return std::visit(
        [](const auto& v) -> std::string {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, bool>) {
                return v ? "true" : "false";
            } else if constexpr (std::is_same_v<T, std::string>) {
                return v;
            } else if constexpr (std::is_same_v<T, double>) {
                char text[32];
                const auto [end, ec] = std::to_chars(text, text + sizeof text, v);
                return std::string(text, end);
            } else {
                return std::to_string(v);
            }
        },
        value);
}

Record options_record(const Options& o) {
    Record r = Record::object();
    r.set("preset", o.preset);
    for (const OptionInfo& info : option_table())
        r.set(info.name, std::visit([](const auto& v) { return Record(v); }, get_option(o, info)));
    return r;
}

std::string_view option_type_name(OptionType type) {
    static constexpr std::array<std::string_view, 5> kNames = {"bool", "int", "seed", "float",
                                                               "setting"};
    return kNames[size_t(type)];
}

}  // namespace sspc
