// SPDX-License-Identifier: GPL-3.0-or-later
// sspc.metrics: the core's error metrics, so Python reports the same figures as every tool.
#include <pybind11/pybind11.h>

#include <string>

#include "array_views.hpp"
#include "bindings.hpp"
#include "sspc/metrics.hpp"

namespace py = pybind11;

namespace sspc::python {

namespace {

using MetricFn = double (*)(const sspc::ImageView&, const sspc::ImageView&);

// Runs `metric` on two arrays of one size (H x W x C, C >= 3; the first three channels count).
double measure(MetricFn metric, py::handle x, py::handle ref) {
    const InputImage a(x, "x", ImageKind::Metric), b(ref, "ref", ImageKind::Metric);
    if (a.width() != b.width() || a.height() != b.height())
        throw py::value_error("x is " + std::to_string(a.width()) + "x" +
                              std::to_string(a.height()) + " but ref is " +
                              std::to_string(b.width()) + "x" + std::to_string(b.height()));
    py::gil_scoped_release release;
    return metric(a.view(), b.view());
}

// temporal_relmse() on four arrays of one size.
double measure_temporal(py::handle x, py::handle x_prev, py::handle ref, py::handle ref_prev) {
    const InputImage a(x, "x", ImageKind::Metric), ap(x_prev, "x_prev", ImageKind::Metric),
        b(ref, "ref", ImageKind::Metric), bp(ref_prev, "ref_prev", ImageKind::Metric);
    for (const auto& [image, name] : {std::pair{&ap, "x_prev"}, {&b, "ref"}, {&bp, "ref_prev"}})
        if (image->width() != a.width() || image->height() != a.height())
            throw py::value_error("x is " + std::to_string(a.width()) + "x" +
                                  std::to_string(a.height()) + " but " + name + " is " +
                                  std::to_string(image->width()) + "x" +
                                  std::to_string(image->height()));
    py::gil_scoped_release release;
    return sspc::temporal_relmse(a.view(), ap.view(), b.view(), bp.view());
}

void add(py::module_& m, const char* name, MetricFn metric, const char* doc) {
    m.def(
        name, [metric](py::handle x, py::handle ref) { return measure(metric, x, ref); },
        py::arg("x"), py::arg("ref"), doc);
}

}  // namespace

void register_metrics(py::module_& parent) {
    py::module_ m = parent.def_submodule(
        "metrics",
        "Image error metrics of the core (the figures the sspc command's --reference prints).\n"
        "Each takes two float arrays H x W x C (C >= 3, first three channels compared; float16\n"
        "and float64 converted) of one size and returns a float.");
    add(m, "relmse", &sspc::relmse,
        "relmse(x, ref) -> float\n\nRelative MSE (the paper's relative L2): mean over pixels and "
        "RGB of\n"
        "(x - ref)^2 / (mean_rgb(ref)^2 + 1e-2).");
    add(m, "mse", &sspc::mse, "mse(x, ref) -> float\n\nMean squared error over pixels and RGB.");
    add(m, "psnr", &sspc::psnr,
        "psnr(x, ref) -> float\n\nPSNR in dB with peak 1 (renders are scene-linear HDR: compare, "
        "don't read as "
        "absolute).");
    add(m, "smape", &sspc::smape,
        "smape(x, ref) -> float\n\nSymmetric mean absolute percentage error: mean of |x - ref| / "
        "(|x| + |ref| + 1e-2).");
    m.def("temporal_relmse", &measure_temporal, py::arg("x"), py::arg("x_prev"), py::arg("ref"),
          py::arg("ref_prev"),
          "temporal_relmse(x, x_prev, ref, ref_prev) -> float\n\nTemporal relMSE of an "
          "animation's frame x after x_prev: relmse(x - x_prev, ref - ref_prev), the\n"
          "frame-to-frame differences pixel by pixel (flicker counts; motion the reference "
          "has does not).");
}

}  // namespace sspc::python
