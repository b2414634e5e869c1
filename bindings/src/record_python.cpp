// SPDX-License-Identifier: GPL-3.0-or-later
#include "record_python.hpp"

#include <cmath>

namespace py = pybind11;

namespace sspc::python {

py::object to_python(const sspc::Record& record) {
    return std::visit(
        [](const auto& v) -> py::object {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::nullptr_t>) {
                return py::none();
            } else if constexpr (std::is_same_v<T, bool>) {
                return py::bool_(v);
            } else if constexpr (std::is_same_v<T, long long> || std::is_same_v<T, std::uint64_t>) {
                return py::int_(v);
            } else if constexpr (std::is_same_v<T, double>) {
                if (!std::isfinite(v)) return py::none();  // as in the JSON report
                return py::float_(v);
            } else if constexpr (std::is_same_v<T, std::string>) {
                return py::str(v);
            } else if constexpr (std::is_same_v<T, sspc::Record::List>) {
                py::list list;
                for (const sspc::Record& item : v) list.append(to_python(item));
                return list;
            } else {
                py::dict dict;
                for (const auto& [key, item] : v) dict[py::str(key)] = to_python(item);
                return dict;
            }
        },
        record.data());
}

}  // namespace sspc::python
