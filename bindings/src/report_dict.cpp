#include "report_dict.hpp"

namespace py = pybind11;

namespace sspc::python {

py::dict report_dict(const std::string& json) {
    return py::module_::import("json").attr("loads")(py::str(json));
}

}  // namespace sspc::python
