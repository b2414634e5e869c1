// sspc.correct_files(): the `sspc` command's whole file route (Blender multilayer EXRs in, the
// seed A file plus the SSPC pass out, written atomically) run in-process.
#include <pybind11/pybind11.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "command_line.hpp"
#include "errors.hpp"
#include "options_binding.hpp"
#include "progress_bridge.hpp"
#include "report_dict.hpp"
#include "sspc_command.hpp"

namespace py = pybind11;

namespace sspc::python {

namespace {

constexpr const char* kDoc =
    R"doc(correct_files(seed_a, seed_b, output, *, preset="paper", options=None, progress=None,
              **overrides) -> report

Runs the `sspc` command's file route in-process: reads the two seed files (Blender
multilayer EXRs), picks the passes by the same rules, corrects, and writes `output` (every
channel and attribute of seed A plus <ViewLayer>.SSPC) to a temporary file that is renamed
into place only when complete. The result is the same as
`sspc seed_a seed_b -o output --preset ... ...` with the same options.

Keyword arguments are the command's options with '_' for '-':
  engine options, as in correct() and sspc.Options: setting, window, epochs, patch_size,
    patch_stride, batch_size, hidden_layers, hidden_width, warmup_step (False: --no-warmup),
    learning_rate_scale, seed, threads, deterministic;
  passes: view_layer ("all" for every view layer), noisy_pass, denoised_pass,
    visibility_pass (e.g. "AO"), use_depth;
  separate files (str or os.PathLike): noisy_a, denoised_a, albedo_a, normal_a,
    visibility_a, depth_a and the same with _b (seed_a and seed_b may then be None);
  output: replace_combined, overwrite_input, reference, report (a JSON file), colorspace,
    preview, preview_display, preview_view; verbose (details into "notes").
Flags take True/False, the others str (paths: str or os.PathLike); None leaves one unset.

progress(fraction, stage) works as for correct() (fraction of the whole run).

Returns the run's report as a dict (the --report document: "sspc_version", "output",
"view_layers": [the engine report of each layer plus "view_layer", "inputs" and, with
reference=, "metrics"]) plus "notes": the command's notes, e.g. which view layer was chosen.

Raises TypeError for unknown keywords and wrong types, ValueError for bad option values and
inconsistent arguments, OSError for unreadable, unsuitable or unwritable files (the
command's message, naming the file and pass), sspc.Cancelled.
)doc";

// File-route keyword arguments: the command's flag for each, and whether it takes a value.
struct FileOption {
    const char* name;
    const char* flag;
    bool is_flag;  // True -> the flag alone; False -> nothing
};

const std::vector<FileOption>& file_options() {
    static const std::vector<FileOption> kOptions = [] {
        std::vector<FileOption> o = {
            {"view_layer", "--view-layer", false},
            {"noisy_pass", "--noisy-pass", false},
            {"denoised_pass", "--denoised-pass", false},
            {"visibility_pass", "--visibility-pass", false},
            {"use_depth", "--use-depth", true},
            {"replace_combined", "--replace-combined", true},
            {"overwrite_input", "--overwrite-input", true},
            {"reference", "--reference", false},
            {"report", "--report", false},
            {"colorspace", "--colorspace", false},
            {"preview", "--preview", false},
            {"preview_display", "--preview-display", false},
            {"preview_view", "--preview-view", false},
            {"verbose", "--verbose", true},
        };
        static const char* const kSeparate[] = {
            "noisy_a",  "--noisy-a",  "denoised_a",   "--denoised-a",   "albedo_a", "--albedo-a",
            "normal_a", "--normal-a", "visibility_a", "--visibility-a", "depth_a",  "--depth-a",
            "noisy_b",  "--noisy-b",  "denoised_b",   "--denoised-b",   "albedo_b", "--albedo-b",
            "normal_b", "--normal-b", "visibility_b", "--visibility-b", "depth_b",  "--depth-b"};
        for (size_t i = 0; i < std::size(kSeparate); i += 2)
            o.push_back({kSeparate[i], kSeparate[i + 1], false});
        return o;
    }();
    return kOptions;
}

std::string type_name(py::handle value) {
    return py::str(py::type::handle_of(value).attr("__name__"));
}

// A str or os.PathLike as a file-system string (TypeError otherwise).
std::string path_text(const char* name, py::handle value) {
    if (!PyUnicode_Check(value.ptr()) && !PyObject_HasAttrString(value.ptr(), "__fspath__"))
        throw py::type_error(std::string(name) + " must be a str or os.PathLike (got " +
                             type_name(value) + ")");
    return py::str(py::module_::import("os").attr("fsdecode")(value));
}

// The command line of one call: "sspc [--flags] -o OUTPUT -- SEED_A SEED_B".
std::vector<std::string> command_arguments(const py::object& seed_a, const py::object& seed_b,
                                           const py::object& output, const std::string& preset,
                                           const py::dict& file_kwargs) {
    std::vector<std::string> argv = {"sspc", "--preset", preset, "-o", path_text("output", output)};
    for (auto [key, value] : file_kwargs) {
        const std::string name = py::str(key);
        const FileOption* option = nullptr;
        for (const FileOption& o : file_options())
            if (name == o.name) option = &o;
        if (value.is_none()) continue;
        if (option->is_flag) {
            if (!PyBool_Check(value.ptr()))
                throw py::type_error(name + " must be True or False (got " + type_name(value) +
                                     ")");
            if (value.ptr() == Py_True) argv.push_back(option->flag);
        } else {
            argv.push_back(option->flag);
            argv.push_back(path_text(option->name, value));
        }
    }
    if (seed_a.is_none() != seed_b.is_none())
        throw py::value_error("give both seed files (seed_a and seed_b) or neither");
    argv.push_back("--");
    if (!seed_a.is_none()) {
        argv.push_back(path_text("seed_a", seed_a));
        argv.push_back(path_text("seed_b", seed_b));
    }
    return argv;
}

std::vector<std::string> known_names() {
    std::vector<std::string> names = option_names();
    for (const FileOption& o : file_options()) names.push_back(o.name);
    return names;
}

py::dict correct_files(const py::object& seed_a, const py::object& seed_b, const py::object& output,
                       const std::string& preset, const py::object& options_obj,
                       const py::object& progress, const py::kwargs& kwargs) {
    // Engine options as correct() reads them; the rest are the command's file options.
    py::dict engine, files;
    for (auto [key, value] : kwargs) {
        const std::string name = py::str(key);
        if (is_option_name(name)) {
            engine[key] = value;
            continue;
        }
        bool known = false;
        for (const FileOption& o : file_options()) known = known || name == o.name;
        if (!known) {
            std::string list;
            for (const std::string& n : known_names()) list += (list.empty() ? "" : ", ") + n;
            throw py::type_error("unknown option '" + name + "' (options: " + list + ")");
        }
        files[key] = value;
    }
    const sspc::Options options = options_from(options_obj, preset, engine);

    const std::vector<std::string> args =
        command_arguments(seed_a, seed_b, output, options.preset, files);
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    sspc::cli::CommandLine cl;
    std::string error;
    if (!sspc::cli::parse_command_line(int(argv.size()), argv.data(), cl, error))
        throw py::value_error(error);
    // The engine options exactly as validated above (the command line cannot spell every
    // combination, e.g. warmup_step=True over a preset without it).
    cl.options = options;
    cl.threads = options.threads;

    std::vector<std::string> notes;
    ProgressBridge bridge(progress);
    sspc::cli::RunHooks hooks;
    hooks.message = [&notes](const std::string& text) { notes.push_back(text); };
    hooks.progress = bridge.hook();
    if (!hooks.progress) hooks.progress = [](float, std::string_view) { return true; };
    sspc::cli::RunResult result;
    {
        py::gil_scoped_release release;
        result = sspc::cli::run_sspc(cl, hooks);
    }
    bridge.rethrow_pending();
    if (result.cancelled || bridge.cancelled())
        throw CancelledError("cancelled by the progress callback; nothing written");
    if (result.exit_code == sspc::cli::kExitUsage) throw py::value_error(result.error);
    if (result.exit_code != sspc::cli::kExitOk) raise_os_error(result.error);
    py::dict report = report_dict(result.report_json);
    py::list note_list;
    for (const std::string& n : notes) note_list.append(n);
    report["notes"] = note_list;
    return report;
}

}  // namespace

void register_correct_files(py::module_& m) {
    m.def("correct_files", &correct_files, py::arg("seed_a"), py::arg("seed_b"), py::arg("output"),
          py::kw_only(), py::arg("preset") = "paper", py::arg("options") = py::none(),
          py::arg("progress") = py::none(), kDoc);
}

}  // namespace sspc::python
