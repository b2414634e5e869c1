// Reports as Python dicts: the engine's (and the command's) JSON reports parsed.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace sspc::python {

/// `json` (sspc::Report::to_json(), or the command's --report document) as a dict, parsed by
/// Python's json module so that the keys and values are exactly the JSON file's. Call with the
/// GIL held.
pybind11::dict report_dict(const std::string& json);

}  // namespace sspc::python
