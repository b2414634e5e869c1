// SPDX-License-Identifier: GPL-3.0-or-later
// sspc.correct_files(): the `sspc` command's whole file route (Blender multilayer EXRs in, the
// seed A file plus the SSPC pass out, written atomically) run in-process.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "errors.hpp"
#include "file_request.hpp"
#include "options_binding.hpp"
#include "progress_bridge.hpp"
#include "record_python.hpp"
#include "sspc_command.hpp"

namespace py = pybind11;

namespace sspc::python {

namespace {

constexpr const char* kDoc =
    R"doc(correct_files(seed_a, seed_b, output, *, preset="paper", options=None, progress=None,
              denoiser=None, **overrides) -> report

Runs the `sspc` command's file route in-process: reads the two seed files (Blender
multilayer EXRs), picks the passes by the same rules, corrects, and writes `output` (every
channel and attribute of seed A plus <ViewLayer>.SSPC) to a temporary file that is renamed
into place only when complete. The result is the same as
`sspc seed_a seed_b -o output --preset ... ...` with the same options.

Keyword arguments, each the command's option of that name with '-' for '_':
  every option of sspc.Options (option_table() lists them), e.g. epochs, use_depth;
  every request field (request_fields() lists them): passes such as view_layer ("all" for
    every view layer) and visibility_pass (e.g. "AO"), outputs such as reference, report
    (a JSON file) and preview, and verbose (details into "notes");
  separate files, named like correct()'s images (noisy_a ... depth_b; str or os.PathLike),
    when a buffer does not come from the seed file (seed_a and seed_b may then be None).
Flags take True/False, paths str or os.PathLike; None leaves a field unset.

progress(fraction, stage) works as for correct() (fraction of the whole run).

denoiser(noisy, albedo, normal) -> H x W x 3 array, if given, makes the denoised images from
the noisy ones (each H x W x 3 float32, scene-linear; albedo and normal None when the frame
has none) instead of reading them, for seeds no denoiser has seen; it is called for each half
of each view layer, on the calling thread, and what it raises ends the run and is raised.
sspc.oidn.denoise is OpenImageDenoise as Cycles runs it.

Returns the run's report as a dict (the --report document: "sspc_version", "output",
"view_layers": [the engine report of each layer plus "view_layer", "inputs" and, with
reference=, "metrics"]) plus "notes": the command's notes, e.g. which view layer was chosen,
and with reference= "metrics_table": the table the command prints on stdout.

Raises TypeError for unknown keywords and wrong types, ValueError for bad option values and
inconsistent arguments, OSError for unreadable, unsuitable or unwritable files (the
command's message, naming the file and pass), sspc.Cancelled.
)doc";

// A str or os.PathLike as a file-system string (TypeError otherwise).
std::string path_text(const std::string& name, py::handle value) {
    if (!PyUnicode_Check(value.ptr()) && !PyObject_HasAttrString(value.ptr(), "__fspath__"))
        throw py::type_error(name + " must be a str or os.PathLike (got " + type_name(value) + ")");
    return py::str(py::module_::import("os").attr("fsdecode")(value));
}

// Sets request field `f` from a Python value (TypeError / ValueError naming it).
void set_field(file_route::FileRequest& r, const file_route::RequestField& f, py::handle v) {
    const std::string name(f.name);
    switch (f.type) {
        case file_route::FieldType::Flag:
            if (!PyBool_Check(v.ptr()))
                throw py::type_error(name + " must be True or False (got " + type_name(v) + ")");
            r.*std::get<bool file_route::FileRequest::*>(f.member) = v.ptr() == Py_True;
            return;
        case file_route::FieldType::Count: {
            if (!PyLong_Check(v.ptr()) || PyBool_Check(v.ptr()))
                throw py::type_error(name + " must be an int (got " + type_name(v) + ")");
            const long long n = v.cast<long long>();
            if (n < 1)
                throw py::value_error(name + " must be >= 1 (got " + std::to_string(n) + ")");
            r.*std::get<std::int64_t file_route::FileRequest::*>(f.member) = n;
            return;
        }
        case file_route::FieldType::Text:
            if (!PyUnicode_Check(v.ptr()))
                throw py::type_error(name + " must be a str (got " + type_name(v) + ")");
            r.*std::get<std::string file_route::FileRequest::*>(f.member) = py::str(v);
            return;
        case file_route::FieldType::Path:
            r.*std::get<std::string file_route::FileRequest::*>(f.member) = path_text(name, v);
            return;
    }
}

std::string known_names() {
    std::string list;
    auto add = [&](std::string_view n) { list += (list.empty() ? "" : ", ") + std::string(n); };
    for (const std::string& n : option_names()) add(n);
    for (const file_route::RequestField& f : file_route::request_fields()) add(f.name);
    for (BufferKind k : kAllBufferKinds)
        for (Half h : kBothHalves) add(buffer_name(h, k));
    return list;
}

// correct_files(denoiser=f): f(noisy, albedo, normal) -> H x W x 3 array, called with the GIL
// held on the thread that called correct_files(), for each half of each view layer. What it
// raises ends the run and is raised again by rethrow_pending().
class DenoiserBridge {
  public:
    explicit DenoiserBridge(py::object callable)
        : callable_(new py::object(std::move(callable)), [](py::object* o) {
              py::gil_scoped_acquire gil;
              delete o;
          }) {}

    file_route::ExternalDenoiser denoiser() {
        file_route::ExternalDenoiser d;
        const py::object& f = *callable_;
        d.name = py::str(py::getattr(f, "__module__", py::str("")));
        const std::string qualname = py::str(py::getattr(f, "__qualname__", py::str(py::repr(f))));
        d.name = (d.name.empty() || d.name == "__main__" ? "" : d.name + ".") + qualname;
        if (py::hasattr(f, "denoiser_name")) d.name = py::str(f.attr("denoiser_name"));
        d.run = [callable = callable_, pending = pending_](const file_route::DenoiserImages& im) {
            return call(*callable, *pending, im);
        };
        return d;
    }

    void rethrow_pending() {
        if (*pending_) {
            py::error_already_set e = std::move(**pending_);
            pending_->reset();
            throw e;
        }
    }

  private:
    static std::string call(const py::object& f, std::optional<py::error_already_set>& pending,
                            const file_route::DenoiserImages& im) {
        py::gil_scoped_acquire gil;
        const std::vector<py::ssize_t> shape = {im.height, im.width, 3};
        auto image = [&](const float* p) -> py::object {
            return p ? py::object(py::array_t<float>(shape, p)) : py::object(py::none());
        };
        try {
            py::array_t<float, py::array::c_style | py::array::forcecast> out =
                f(image(im.noisy), image(im.albedo), image(im.normal));
            if (out.ndim() != 3 || out.shape(0) != im.height || out.shape(1) != im.width ||
                out.shape(2) < 3)
                return "it returned an array of shape " +
                       std::string(py::str(py::object(out.attr("shape")))) + ", not (" +
                       std::to_string(im.height) + ", " + std::to_string(im.width) + ", 3)";
            const float* src = out.data();
            const size_t channels = size_t(out.shape(2)), pixels = size_t(im.width) * im.height;
            for (size_t i = 0; i < pixels; ++i)
                for (size_t c = 0; c < 3; ++c) im.output[3 * i + c] = src[channels * i + c];
            return {};
        } catch (py::error_already_set& e) {
            std::string what = e.what();
            pending.emplace(std::move(e));
            return "it raised " + what;
        }
    }

    std::shared_ptr<py::object> callable_;
    std::shared_ptr<std::optional<py::error_already_set>> pending_ =
        std::make_shared<std::optional<py::error_already_set>>();
};

// The request of one call: engine options as correct() reads them, then every other keyword
// as the request field or separate file it names. None leaves a field unset.
file_route::FileRequest request_of(const py::object& seed_a, const py::object& seed_b,
                                   const py::object& output, const std::string& preset,
                                   const py::object& options_obj, const py::kwargs& kwargs) {
    file_route::FileRequest r;
    py::dict engine;
    for (auto [key, value] : kwargs) {
        const std::string name = py::str(key);
        Half half;
        BufferKind kind;
        if (is_option_name(name)) {
            engine[key] = value;
        } else if (const file_route::RequestField* f = file_route::find_request_field(name)) {
            if (name == "output") throw py::type_error("output is given twice");
            if (!value.is_none()) set_field(r, *f, value);
        } else if (file_route::parse_buffer_name(name, half, kind)) {
            if (!value.is_none()) r.separate[size_t(half)][size_t(kind)] = path_text(name, value);
        } else {
            throw py::type_error("unknown option '" + name + "' (options: " + known_names() + ")");
        }
    }
    r.options = options_from(options_obj, preset, engine);
    r.output = path_text("output", output);
    if (seed_a.is_none() != seed_b.is_none())
        throw py::value_error("give both seed files (seed_a and seed_b) or neither");
    if (!seed_a.is_none()) r.seeds = {path_text("seed_a", seed_a), path_text("seed_b", seed_b)};
    if (r.verbose && r.quiet) throw py::value_error("verbose and quiet contradict each other");
    return r;
}

py::dict correct_files(const py::object& seed_a, const py::object& seed_b, const py::object& output,
                       const std::string& preset, const py::object& options_obj,
                       const py::object& progress, const py::object& denoiser,
                       const py::kwargs& kwargs) {
    file_route::FileRequest request =
        request_of(seed_a, seed_b, output, preset, options_obj, kwargs);
    if (!denoiser.is_none() && !PyCallable_Check(denoiser.ptr()))
        throw py::type_error("denoiser must be a callable (got " + type_name(denoiser) + ")");
    std::optional<DenoiserBridge> denoiser_bridge;
    if (!denoiser.is_none()) request.denoiser = denoiser_bridge.emplace(denoiser).denoiser();
    std::vector<std::string> notes;
    ProgressBridge bridge(progress);
    file_route::RunHooks hooks;
    hooks.message = [&notes](const std::string& text) { notes.push_back(text); };
    hooks.progress = bridge.hook();
    if (!hooks.progress) hooks.progress = [](float, std::string_view) { return true; };
    file_route::RunResult result;
    {
        py::gil_scoped_release release;
        result = file_route::run_sspc(request, hooks);
    }
    bridge.rethrow_pending();
    if (denoiser_bridge) denoiser_bridge->rethrow_pending();
    if (result.cancelled || bridge.cancelled())
        throw CancelledError("cancelled by the progress callback; nothing written");
    if (result.exit_code == file_route::kExitUsage) throw py::value_error(result.error);
    if (result.exit_code != file_route::kExitOk) raise_os_error(result.error);
    py::dict report = to_python(result.report);
    py::list note_list;
    for (const std::string& n : notes) note_list.append(n);
    report["notes"] = note_list;
    if (!result.metrics_text.empty()) report["metrics_table"] = result.metrics_text;
    return report;
}

py::list request_fields() {
    py::list rows;
    for (const file_route::RequestField& f : file_route::request_fields()) {
        static const char* const kTypes[] = {"path", "text", "flag", "count"};
        py::dict row;
        row["name"] = std::string(f.name);
        row["type"] = kTypes[int(f.type)];
        row["section"] = std::string(f.section);
        row["doc"] = std::string(f.doc);
        rows.append(row);
    }
    return rows;
}

}  // namespace

void register_correct_files(py::module_& m) {
    m.def("request_fields", &request_fields,
          R"doc(request_fields() -> list[dict]

The keyword arguments of correct_files() besides the options and the separate files: {'name',
'type' ('path', 'text', 'flag' or 'count'), 'section', 'doc'}. The command line spells each
name with dashes.)doc");
    m.def("correct_files", &correct_files, py::arg("seed_a"), py::arg("seed_b"), py::arg("output"),
          py::kw_only(), py::arg("preset") = "paper", py::arg("options") = py::none(),
          py::arg("progress") = py::none(), py::arg("denoiser") = py::none(), kDoc);
}

}  // namespace sspc::python
