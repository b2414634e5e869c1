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
#include "report_dict.hpp"
#include "sspc/sspc.hpp"

namespace py = pybind11;

namespace sspc::python {

namespace {

constexpr const char* kDoc =
    R"doc(correct(noisy_a, noisy_b, denoised_a, denoised_b, *, albedo_a=None, albedo_b=None,
        normal_a=None, normal_b=None, visibility_a=None, visibility_b=None, depth_a=None,
        depth_b=None, preset="paper", options=None, progress=None, halves=False,
        **overrides)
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
"adam_steps", "learning_rate", network sizes, "threads", "simd_target", "non_finite" (NaN/Inf
samples replaced by 0, per buffer), and "converted_inputs" (the buffers that were copied to
float32 rather than read in place), and "estimates": reference-free estimated relMSE of the
noisy, denoised, corrected and output halves (an estimate of each half's error against the
other half's noisy image; compare them, they are not measurements). halves=True also returns
the two corrected halves g_A, g_B (H x W x 3 float32, after the safety net, before averaging):
the images the estimates are about.

Raises TypeError for non-arrays and unknown keywords, ValueError for bad shapes, dtypes,
sizes and option values (the core's message, naming the argument), sspc.Cancelled, and
RuntimeError for internal failures (e.g. out of memory).
)doc";

constexpr int kBuffers = 12;
constexpr std::array<const char*, kBuffers> kNames = {
    "noisy_a",  "noisy_b",  "denoised_a",   "denoised_b",   "albedo_a", "albedo_b",
    "normal_a", "normal_b", "visibility_a", "visibility_b", "depth_a",  "depth_b"};

ImageKind kind_of(int buffer) { return buffer < 8 ? ImageKind::Colour : ImageKind::Scalar; }

sspc::ImageView* slot(sspc::Inputs& in, int buffer) {
    sspc::ImageView* const slots[kBuffers] = {
        &in.noisy_a,  &in.noisy_b,  &in.denoised_a,   &in.denoised_b,   &in.albedo_a, &in.albedo_b,
        &in.normal_a, &in.normal_b, &in.visibility_a, &in.visibility_b, &in.depth_a,  &in.depth_b};
    return slots[buffer];
}

py::tuple correct(const std::array<py::object, kBuffers>& images, const std::string& preset,
                  const py::object& options_obj, const py::object& progress, bool halves,
                  const py::kwargs& overrides) {
    const sspc::Options options = options_from(options_obj, preset, overrides);

    std::array<std::optional<InputImage>, kBuffers> inputs;
    sspc::Inputs in;
    py::list converted;
    for (int i = 0; i < kBuffers; ++i) {
        if (i >= 4 && images[size_t(i)].is_none()) continue;
        inputs[size_t(i)].emplace(images[size_t(i)], kNames[size_t(i)], kind_of(i));
        *slot(in, i) = inputs[size_t(i)]->view();
        if (inputs[size_t(i)]->converted()) converted.append(kNames[size_t(i)]);
    }

    sspc::MutableImageView dst;
    py::array_t<float> image = new_rgb_image(in.noisy_a.height, in.noisy_a.width, dst);
    sspc::ExtraOutputs extra;
    py::object half_a = py::none(), half_b = py::none();
    if (halves) {
        half_a = new_rgb_image(in.noisy_a.height, in.noisy_a.width, extra.corrected_a);
        half_b = new_rgb_image(in.noisy_a.height, in.noisy_a.width, extra.corrected_b);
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
    py::dict report_object = report_dict(report.to_json());
    report_object["converted_inputs"] = converted;
    if (halves) return py::make_tuple(image, report_object, py::make_tuple(half_a, half_b));
    return py::make_tuple(image, report_object);
}

}  // namespace

void register_correct(py::module_& m) {
    m.def(
        "correct",
        [](py::object noisy_a, py::object noisy_b, py::object denoised_a, py::object denoised_b,
           py::object albedo_a, py::object albedo_b, py::object normal_a, py::object normal_b,
           py::object visibility_a, py::object visibility_b, py::object depth_a, py::object depth_b,
           const std::string& preset, py::object options, py::object progress, bool halves,
           py::kwargs overrides) {
            return correct({noisy_a, noisy_b, denoised_a, denoised_b, albedo_a, albedo_b, normal_a,
                            normal_b, visibility_a, visibility_b, depth_a, depth_b},
                           preset, options, progress, halves, overrides);
        },
        py::arg("noisy_a"), py::arg("noisy_b"), py::arg("denoised_a"), py::arg("denoised_b"),
        py::kw_only(), py::arg("albedo_a") = py::none(), py::arg("albedo_b") = py::none(),
        py::arg("normal_a") = py::none(), py::arg("normal_b") = py::none(),
        py::arg("visibility_a") = py::none(), py::arg("visibility_b") = py::none(),
        py::arg("depth_a") = py::none(), py::arg("depth_b") = py::none(),
        py::arg("preset") = "paper", py::arg("options") = py::none(),
        py::arg("progress") = py::none(), py::arg("halves") = false, kDoc);
}

}  // namespace sspc::python
