// SPDX-License-Identifier: GPL-3.0-or-later
#include "errors.hpp"

namespace py = pybind11;

namespace sspc::python {

std::string type_name(py::handle value) {
    return py::str(py::type::handle_of(value).attr("__name__"));
}

void raise_os_error(const std::string& message) {
    PyErr_SetString(PyExc_OSError, message.c_str());
    throw py::error_already_set();
}

void register_errors(py::module_& m) {
    py::exception<CancelledError>& cancelled =
        py::register_exception<CancelledError>(m, "Cancelled", PyExc_Exception);
    cancelled.attr("__module__") = "sspc";
    cancelled.attr("__doc__") =
        "Raised by correct() and correct_files() when the progress callback returned False.\n"
        "Nothing is returned or written then. (Ctrl-C cancels too, but raises\n"
        "KeyboardInterrupt.)";
}

}  // namespace sspc::python
