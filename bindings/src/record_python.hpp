// SPDX-License-Identifier: GPL-3.0-or-later
// Records (sspc/record.hpp) as Python objects: how reports cross into Python.
#pragma once

#include <pybind11/pybind11.h>

#include "sspc/record.hpp"

namespace sspc::python {

/// `record` as Python objects: None, bool, int, float, str, list and dict (keys in the
/// record's order); NaN and infinities become None, as in the JSON report. Call with the GIL
/// held.
pybind11::object to_python(const sspc::Record& record);

}  // namespace sspc::python
