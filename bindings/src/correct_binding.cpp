// SPDX-License-Identifier: GPL-3.0-or-later
// sspc.correct(): one frame from NumPy arrays to a corrected array and a report dict.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <optional>
#include <string>

#include "array_views.hpp"
#include "bindings.hpp"
#include "errors.hpp"
#include "options_binding.hpp"
#include "progress_bridge.hpp"
#include "record_python.hpp"
#include "sspc/sspc.hpp"

namespace py = pybind11;

namespace sspc::python {

namespace {

constexpr const char* kDoc =
    R"doc(correct(noisy_a, noisy_b, denoised_a, denoised_b, *, albedo_a=None, albedo_b=None,
        normal_a=None, normal_b=None, visibility_a=None, visibility_b=None, depth_a=None,
        depth_b=None, preset="paper", options=None, progress=None, halves=False,
        warm_start=None, motion=None, **overrides)
    -> (image, report), or (image, report, (corrected_a, corrected_b)) with halves=True

Post-corrects one frame rendered as two independent halves A and B (two seeds, half the
samples each): trains the parameter network on this frame alone and returns
max(0.5 * (g(yA, zA) + g(yB, zB)), 0).

Images are NumPy arrays H x W x C of one size: noisy (y) and denoised (z = D(y)) colours,
albedo and normal with C = 3 or 4 (alpha ignored); visibility and depth H x W or H x W x C
(channel 0 read). Feature buffers are optional per kind but must be given for both halves or
neither; a missing kind is removed from the model. float32 arrays are read in place, any
strides (slices, transposes) included; float16 and float64 are converted.

The options start from `options` (an sspc.Options) when given, else from `preset` (see
presets()), and keyword overrides named like Options' attributes are applied on top:
correct(..., preset="fast", epochs=3, seed=1, threads=2).

The GIL is released during the computation. progress(fraction, stage), if given, is called
between units of work on the calling thread with the GIL held; returning False cancels
(sspc.Cancelled). Ctrl-C cancels too and raises KeyboardInterrupt; an exception the callback
raises cancels and propagates.

Returns a new float32 array H x W x 3 and the report: a dict with the options used,
"features", "timings" (seconds per stage), "total_seconds", "loss_per_epoch", "warmup_loss",
"adam_steps", "learning_rate", network sizes, "threads", "simd_target", "inference_slabs" and
"peak_memory_bytes" (the process's peak resident memory; see memory_budget), "non_finite"
(NaN/Inf samples replaced by 0, per buffer), and "converted_inputs" (the buffers that were
copied to float32 rather than read in place), and "estimates": reference-free estimated
relMSE of the noisy, denoised, corrected and output halves (an estimate of each half's error
against the other half's noisy image; compare them, they are not measurements). halves=True
also returns the two corrected halves g_A, g_B (H x W x 3 float32, after the safety net,
before averaging): the images the estimates are about. report["model_state"] is the trained
network (an sspc.ModelState); the next frame of an animation given it as warm_start= starts
from it and trains warm_start_epochs epochs (its model, which must be the options' unless
preset "auto", replaces the options' window, network size and features;
report["warm_start_frames"] says how many frames it had seen). motion (H x W x C, C >= 2:
Blender's Vector pass, X and Y in pixels to where each pixel was in the previous frame, Y
upwards) with depth and a warm_start of a frame that had depth lets temporal_history blend
each tile towards the previous frame's output moved along it, where the estimate says that is
better (report["temporal_history"]).

Raises TypeError for non-arrays and unknown keywords, ValueError for bad shapes, dtypes,
sizes and option values (the core's message, naming the argument), sspc.Cancelled, and
RuntimeError for internal failures (e.g. out of memory).
)doc";

// How many images correct() takes positionally: the required kinds, each for A then B.
size_t positional_images() {
    size_t count = 0;
    for (BufferKind k : kAllBufferKinds) count += buffer_kind_required(k) ? kBothHalves.size() : 0;
    return count;
}

// The image argument of buffer (h, k): positional or keyword; None when not given.
py::object image_argument(const py::args& args, py::dict& kwargs, size_t position, Half h,
                          BufferKind k) {
    const std::string name = buffer_name(h, k);
    const bool required = buffer_kind_required(k);
    if (required && position < args.size()) {
        if (kwargs.contains(name.c_str()))
            throw py::type_error("correct() got two values for " + name);
        return args[position];
    }
    if (!kwargs.contains(name.c_str())) {
        if (required) throw py::type_error(name + " is required (got None)");
        return py::none();
    }
    return kwargs.attr("pop")(name);
}

// A keyword argument of correct() that is not an option, removed from `kwargs`.
py::object take(py::dict& kwargs, const char* name, py::object fallback) {
    return kwargs.contains(name) ? kwargs.attr("pop")(name) : fallback;
}

py::tuple correct(const py::args& args, const py::kwargs& keywords) {
    const size_t max_positional = positional_images();
    if (args.size() > max_positional)
        throw py::type_error("correct() takes at most " + std::to_string(max_positional) +
                             " positional arguments (the noisy and denoised images)");
    py::dict kwargs = keywords.attr("copy")();
    std::array<std::array<py::object, kBufferKinds>, 2> images;
    size_t position = 0;
    for (BufferKind k : kAllBufferKinds)
        for (Half h : kBothHalves) {
            images[size_t(h)][size_t(k)] = image_argument(args, kwargs, position, h, k);
            if (buffer_kind_required(k)) ++position;
        }
    const py::object preset = take(kwargs, "preset", py::str("paper"));
    const py::object options_obj = take(kwargs, "options", py::none());
    const py::object progress = take(kwargs, "progress", py::none());
    const py::object halves_obj = take(kwargs, "halves", py::bool_(false));
    const py::object warm_obj = take(kwargs, "warm_start", py::none());
    const py::object motion_obj = take(kwargs, "motion", py::none());
    const sspc::ModelState* warm = nullptr;
    if (!warm_obj.is_none()) {
        if (!py::isinstance<sspc::ModelState>(warm_obj))
            throw py::type_error("warm_start must be an sspc.ModelState (got " +
                                 type_name(warm_obj) + ")");
        warm = &warm_obj.cast<const sspc::ModelState&>();
    }
    if (!PyUnicode_Check(preset.ptr()))
        throw py::type_error("preset must be a str (got " + type_name(preset) + ")");
    if (!PyBool_Check(halves_obj.ptr())) throw py::type_error("halves must be True or False");
    const bool halves = halves_obj.ptr() == Py_True;
    const sspc::Options options = options_from(options_obj, py::str(preset), kwargs);

    std::array<std::array<std::optional<InputImage>, kBufferKinds>, 2> inputs;
    sspc::Inputs in;
    py::list converted;
    for (BufferKind k : kAllBufferKinds)
        for (Half h : kBothHalves) {
            const py::object& image = images[size_t(h)][size_t(k)];
            if (image.is_none() && !buffer_kind_required(k)) continue;
            const std::string name = buffer_name(h, k);
            std::optional<InputImage>& input = inputs[size_t(h)][size_t(k)];
            input.emplace(image, name,
                          buffer_kind_channels(k) == 3 ? ImageKind::Colour : ImageKind::Scalar);
            in.view(h, k) = input->view();
            if (input->converted()) converted.append(name);
        }
    std::optional<InputImage> motion;
    if (!motion_obj.is_none()) {
        motion.emplace(motion_obj, "motion", ImageKind::Motion);
        in.motion = motion->view();
        if (motion->converted()) converted.append("motion");
    }
    const sspc::ImageView& noisy_a = in.view(Half::A, BufferKind::Noisy);

    sspc::MutableImageView dst;
    py::array_t<float> image = new_rgb_image(noisy_a.height, noisy_a.width, dst);
    in.warm_start = warm;
    sspc::ModelState state;
    sspc::ExtraOutputs extra;
    extra.model_state = &state;
    py::object half_a = py::none(), half_b = py::none();
    if (halves) {
        half_a = new_rgb_image(noisy_a.height, noisy_a.width, extra.corrected_a);
        half_b = new_rgb_image(noisy_a.height, noisy_a.width, extra.corrected_b);
    }
    ProgressBridge bridge(progress);
    const sspc::ProgressFn hook = bridge.hook();
    sspc::Report report;
    sspc::Status status;
    {
        py::gil_scoped_release release;
        status = sspc::correct(dst, in, options, &report, hook, extra);
    }
    bridge.rethrow_pending();
    if (bridge.cancelled()) throw CancelledError("cancelled by the progress callback");
    switch (status.code) {
        case sspc::Status::Code::Ok:
            break;
        case sspc::Status::Code::InvalidArgument:
            throw py::value_error(status.message);
        case sspc::Status::Code::Cancelled:
            throw CancelledError(status.message);
        case sspc::Status::Code::Internal:
            throw std::runtime_error(status.message);
    }
    py::dict report_object = to_python(report.to_record());
    report_object["converted_inputs"] = converted;
    report_object["model_state"] = py::cast(std::move(state));
    if (halves) return py::make_tuple(image, report_object, py::make_tuple(half_a, half_b));
    return py::make_tuple(image, report_object);
}

}  // namespace

void register_correct(py::module_& m) {
    m.def("correct", &correct, kDoc);
    m.def(
        "buffer_kinds",
        [] {
            py::list kinds;
            for (BufferKind k : kAllBufferKinds) {
                py::dict kind;
                kind["name"] = std::string(buffer_kind_name(k));
                kind["required"] = buffer_kind_required(k);
                kind["channels"] = buffer_kind_channels(k);
                kinds.append(kind);
            }
            return kinds;
        },
        R"doc(buffer_kinds() -> list[dict]

The kinds of image of one half, in order: {'name', 'required', 'channels'}. correct() takes
each as <name>_a and <name>_b; correct_files() takes them as separate files.)doc");
}

}  // namespace sspc::python
