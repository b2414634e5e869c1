// SPDX-License-Identifier: GPL-3.0-or-later
// The extension module sspc._sspc; the package bindings/python/sspc re-exports it as `sspc`.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "errors.hpp"
#include "options_binding.hpp"
#include "sspc/sspc.hpp"

namespace py = pybind11;

namespace sspc::python {

#ifndef SSPC_PYTHON_HAVE_FILES
void register_correct_files(py::module_& m) {
    m.def(
        "correct_files",
        [](py::args, py::kwargs) {
            throw std::runtime_error(
                "this sspc module was built without OpenImageIO (oiio_plugin): no correct_files()");
        },
        "Unavailable: this sspc module was built without OpenImageIO (oiio_plugin).");
}
#endif

}  // namespace sspc::python

PYBIND11_MODULE(_sspc, m) {
    m.doc() =
        "sspc: self-supervised post-correction of denoised Monte Carlo renders (Back, Hua, "
        "Hachisuka, Moon, SIGGRAPH 2022). The extension module; import `sspc` instead.";
    m.attr("__version__") = sspc::version();
    // Every docstring starts with a Python signature; pybind11's would say "object" throughout.
    py::options options;
    options.disable_function_signatures();
    sspc::python::register_errors(m);
    sspc::python::register_options(m);
    sspc::python::register_model_state(m);
    sspc::python::register_correct(m);
    sspc::python::register_correct_files(m);
    sspc::python::register_metrics(m);
}
