// SPDX-License-Identifier: GPL-3.0-or-later
// The exceptions the module raises: sspc.Cancelled, and OSError for the file layer.
#pragma once

#include <pybind11/pybind11.h>

#include <stdexcept>
#include <string>

namespace sspc::python {

/// Thrown by the bindings when a run was cancelled; becomes sspc.Cancelled in Python.
class CancelledError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// The name of `value`'s Python type ("str", "int"), for TypeError messages.
std::string type_name(pybind11::handle value);

/// Raises OSError(message) in Python (pybind11 has no C++ type for it). Call with the GIL held.
[[noreturn]] void raise_os_error(const std::string& message);

/// Creates sspc.Cancelled (a subclass of Exception) in `m` and maps CancelledError to it.
void register_errors(pybind11::module_& m);

}  // namespace sspc::python
