// SPDX-License-Identifier: GPL-3.0-or-later
#include "command_line.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>
#include <tuple>
#include <vector>

#include "sspc/option_table.hpp"
#include "sspc/sspc.hpp"

namespace sspc::file_route {

namespace {

// "--visibility-pass" -> "visibility_pass" (command_line_flag() the other way).
std::string name_of(std::string_view flag) {
    std::string name(flag.substr(2));
    std::replace(name.begin(), name.end(), '-', '_');
    return name;
}

// Spellings of earlier versions, for a helpful error.
std::optional<std::string_view> renamed(std::string_view flag) {
    static constexpr std::pair<std::string_view, std::string_view> kRenamed[] = {
        {"--no-albedo", "--no-use-albedo"},
        {"--no-normal", "--no-use-normal"},
        {"--no-visibility", "--no-use-visibility"},
        {"--no-warmup", "--no-warmup-step"},
        {"--early-stopping", "--early-stopping-patience"},
    };
    for (auto [old, now] : kRenamed)
        if (flag == old) return now;
    return std::nullopt;
}

std::string preset_list() {
    std::string s;
    for (const std::string& n : sspc::preset_names()) s += (s.empty() ? "" : "|") + n;
    return s;
}

bool is_boolean(std::string_view name) {
    if (const sspc::OptionInfo* o = sspc::find_option(name)) return o->type == OptionType::Bool;
    if (const RequestField* f = find_request_field(name)) return f->type == FieldType::Flag;
    return false;
}

// Sets request field `f` from the command line's text; "" or the problem.
std::string set_field(FileRequest& r, const RequestField& f, const std::string& flag,
                      std::optional<std::string_view> value, bool negated) {
    if (f.type == FieldType::Flag) {
        if (value) return flag + " takes no value";
        r.*std::get<bool FileRequest::*>(f.member) = !negated;
        return {};
    }
    if (!value) return flag + " needs a value";
    if (value->empty()) return flag + " needs a non-empty value";
    if (f.type == FieldType::Count) {
        std::int64_t n = 0;
        const auto [ptr, ec] = std::from_chars(value->data(), value->data() + value->size(), n);
        if (ec != std::errc() || ptr != value->data() + value->size() || n < 1)
            return flag + " needs a whole number >= 1 (got '" + std::string(*value) + "')";
        r.*std::get<std::int64_t FileRequest::*>(f.member) = n;
        return {};
    }
    r.*std::get<std::string FileRequest::*>(f.member) = std::string(*value);
    return {};
}

// Breaks `text` into lines of at most `width` characters, each after `indent` spaces but the
// first.
std::string wrapped(std::string_view text, size_t indent, size_t width) {
    std::string out, line;
    size_t start = 0;
    while (start < text.size()) {
        size_t end = text.find(' ', start);
        if (end == std::string_view::npos) end = text.size();
        const std::string_view word = text.substr(start, end - start);
        if (!line.empty() && line.size() + 1 + word.size() > width) {
            out += line + "\n" + std::string(indent, ' ');
            line.clear();
        }
        if (!line.empty()) line += ' ';
        line += word;
        start = end + 1;
    }
    return out + line + "\n";
}

// One --help entry: the flag and its value in a 26-column margin, the doc beside it.
std::string entry(const std::string& head, std::string_view doc) {
    constexpr size_t kMargin = 26, kWidth = 92 - kMargin;
    std::string text = "  " + head;
    if (text.size() + 1 >= kMargin)
        text += "\n" + std::string(kMargin, ' ');
    else
        text += std::string(kMargin - text.size(), ' ');
    return text + wrapped(doc, kMargin, kWidth);
}

std::string option_entries() {
    std::string s;
    for (const sspc::OptionInfo& o : sspc::option_table()) {
        std::string head = command_line_flag(o.name), doc(o.doc);
        if (o.type == OptionType::Bool) {
            head += ", --no-" + head.substr(2);
        } else {
            head += std::string(" ") + (o.type == OptionType::Real      ? "X"
                                        : o.type == OptionType::Setting ? "A|B|C|D"
                                                                        : "N");
        }
        if (o.type == OptionType::Int || o.type == OptionType::Real) {
            const std::string lo = sspc::option_value_text(o.min);
            doc += std::isinf(o.max) ? " (>= " + lo + ")"
                                     : " (" + lo + ".." + sspc::option_value_text(o.max) + ")";
        }
        s += entry(head, doc);
    }
    return s;
}

std::string field_entries(std::string_view section) {
    std::string s;
    for (const RequestField& f : request_fields()) {
        if (f.section != section) continue;
        std::string head = command_line_flag(f.name);
        if (f.name == "output") head = "-o, " + head;
        if (f.name == "verbose") head = "-v, " + head;
        if (f.name == "quiet") head = "-q, " + head;
        if (!f.metavar.empty()) head.append(" ").append(f.metavar);
        std::string doc(f.doc);
        if (f.type == FieldType::Count)
            doc += " (default " + std::to_string(FileRequest{}.*std::get<2>(f.member)) + ")";
        s += entry(head, doc);
    }
    return s;
}

// One named argument: "--no-use-albedo" is option use_albedo, negated; "--epochs=3" carries
// its value.
struct Flag {
    std::string text;  // as given, without "=value"
    std::string name;  // "use_albedo"
    bool negated = false;
    std::optional<std::string> inline_value;
};

Flag split_flag(std::string arg) {
    static const std::pair<std::string_view, std::string_view> kShort[] = {
        {"-o", "--output"}, {"-v", "--verbose"}, {"-q", "--quiet"}, {"-h", "--help"}};
    for (auto [short_form, long_form] : kShort)
        if (arg == short_form) arg = long_form;
    Flag f;
    if (const size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
        f.inline_value = arg.substr(eq + 1);
        arg.resize(eq);
    }
    f.text = arg;
    f.name = arg.rfind("--", 0) == 0 ? name_of(arg) : "";
    f.negated = f.name.rfind("no_", 0) == 0 && is_boolean(f.name.substr(3));
    if (f.negated) f.name = f.name.substr(3);
    return f;
}

// What the arguments say before the preset is known: engine options are applied over it at
// the end, in the order given.
struct Parse {
    CommandLine cl;
    std::string preset = "paper";
    std::vector<std::tuple<const sspc::OptionInfo*, std::string, std::string>> options;  // flag
};

// Takes one named argument and its value (none for booleans); "" or the problem.
std::string take(Parse& p, const Flag& f, std::optional<std::string_view> value) {
    Half half;
    BufferKind kind;
    const sspc::OptionInfo* option = sspc::find_option(f.name);
    const RequestField* field = find_request_field(f.name);
    const bool buffer = parse_buffer_name(f.name, half, kind);
    if (f.name != "preset" && !option && !field && !buffer) {
        const std::optional<std::string_view> now = renamed(f.text);
        return "unknown option '" + f.text + "'" +
               (now ? " (now " + std::string(*now) + ")" : " (see sspc --help)");
    }
    const bool boolean = is_boolean(f.name);
    if (boolean && f.inline_value) return f.text + " takes no value";
    if (!boolean && !value) return f.text + " needs a value";
    if (field) return set_field(p.cl.request, *field, f.text, value, f.negated);
    if (option) {
        p.options.emplace_back(option, f.text,
                               boolean ? (f.negated ? "false" : "true") : std::string(*value));
    } else if (buffer) {
        if (value->empty()) return f.text + " needs a file name";
        p.cl.request.separate[size_t(half)][size_t(kind)] = std::string(*value);
    } else {
        p.preset = std::string(*value);
    }
    return {};
}

// The options: the preset, then each engine option in the order given, validated.
std::string finish(Parse& p) {
    FileRequest& r = p.cl.request;
    const std::optional<sspc::Options> start = sspc::preset(p.preset);
    if (!start) return "unknown preset '" + p.preset + "' (have: " + preset_list() + ")";
    r.options = *start;
    for (const auto& [option, flag, text] : p.options)
        if (std::string problem = sspc::set_option_text(r.options, *option, text); !problem.empty())
            return flag + " " + problem;
    if (std::string problem = sspc::validate(r.options); !problem.empty())
        return "bad option: " + problem;
    if (r.verbose && r.quiet) return "-v and -q contradict each other";
    return {};
}

}  // namespace

bool parse_command_line(int argc, const char* const* argv, CommandLine& out, std::string& error) {
    Parse p;
    bool only_positional = false;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (only_positional || arg.size() < 2 || arg[0] != '-') {
            p.cl.request.seeds.push_back(arg);
            continue;
        }
        if (arg == "--") {
            only_positional = true;
            continue;
        }
        const Flag f = split_flag(arg);
        if (f.text == "--help" || f.text == "--version") {
            (f.text == "--help" ? p.cl.help : p.cl.version) = true;
            continue;
        }
        // The value of a non-boolean argument: after '=' or the next argument.
        std::optional<std::string_view> value = f.inline_value;
        if (!is_boolean(f.name) && !value && i + 1 < argc) value = argv[++i];
        if (error = take(p, f, value); !error.empty()) return false;
    }
    if (!p.cl.help && !p.cl.version)
        if (error = finish(p); !error.empty()) return false;
    out = std::move(p.cl);
    return true;
}

std::string usage_text() {
    std::string presets;
    for (const std::string& n : sspc::preset_names())
        presets += entry("  " + n + ":", sspc::preset_description(n));
    std::string kinds;
    for (BufferKind k : kAllBufferKinds)
        kinds += (kinds.empty() ? "" : ", ") + std::string(buffer_kind_name(k));
    return std::string("sspc ") + sspc::version() +
           " -- self-supervised post-correction of denoised Monte Carlo renders\n"
           "(Back et al., SIGGRAPH 2022)\n"
           "\n"
           "Usage: sspc SEED_A.exr SEED_B.exr -o OUT.exr [options]\n"
           "       sspc --noisy-a F --denoised-a F ... --noisy-b F ... -o OUT.exr [options]\n"
           "       sspc --frames 1-24 A_####.exr B_####.exr -o OUT_####.exr [options]\n"
           "\n"
           "SEED_A and SEED_B are the same frame rendered twice with different seeds, each with\n"
           "half the samples, as Blender multilayer EXRs. OUT.exr holds every channel and\n"
           "attribute of SEED_A plus the corrected image as the pass <ViewLayer>.SSPC.\n"
           "\n"
           "General:\n" +
           field_entries("General") + entry("-h, --help", "this text;  --version: the version") +
           "\n"
           "Correction (every option overrides the preset; booleans also as --no-NAME):\n" +
           entry("--preset NAME", "starting options (default paper):") + presets +
           option_entries() +
           "Every run prints reference-free error estimates (each half against the other\n"
           "half's noisy image): relMSE of a half-budget image, for comparing, not measuring.\n"
           "\n"
           "Passes (Blender multilayer names <ViewLayer>.<Pass>.<R|G|B|A|X|Y|Z>):\n" +
           field_entries("Passes") +
           "  'Denoising Albedo' and 'Denoising Normal' are required unless --no-use-albedo /\n"
           "  --no-use-normal; 'Denoising Depth' is read with --use-depth.\n" +
           entry("--KIND-a F, --KIND-b F",
                 "take that buffer of seed A/B from a separate file (R G B / X Y Z / first "
                 "channel) instead; KIND: " +
                     kinds) +
           "\n"
           "Output:\n" +
           field_entries("Output") +
           "\n"
           "Animation (a frame that starts from the frame before trains warm_start_epochs):\n" +
           field_entries("Animation") +
           "\n"
           "Exit status: 0 on success, 1 on errors, 2 on usage errors, 130 when interrupted.\n";
}

}  // namespace sspc::file_route
