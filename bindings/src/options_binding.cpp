// SPDX-License-Identifier: GPL-3.0-or-later
#include "options_binding.hpp"

#include <pybind11/stl.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "errors.hpp"
#include "record_python.hpp"
#include "sspc/option_table.hpp"

namespace py = pybind11;

namespace sspc::python {

namespace {

// A Python value as option `info`'s value; TypeError / ValueError naming the option.
sspc::OptionValue option_value(const sspc::OptionInfo& info, py::handle v) {
    const std::string name(info.name);
    const bool is_int = PyLong_Check(v.ptr()) && !PyBool_Check(v.ptr());
    switch (info.type) {
        case sspc::OptionType::Bool:
            if (!PyBool_Check(v.ptr()))
                throw py::type_error(name + " must be True or False (got " + type_name(v) + ")");
            return v.ptr() == Py_True;
        case sspc::OptionType::Int: {
            if (!is_int) throw py::type_error(name + " must be an int (got " + type_name(v) + ")");
            int overflow = 0;
            const long long n = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
            if (overflow != 0) throw py::value_error(name + " is out of range");
            return n;
        }
        case sspc::OptionType::Seed: {
            if (!is_int) throw py::type_error(name + " must be an int (got " + type_name(v) + ")");
            const unsigned long long n = PyLong_AsUnsignedLongLong(v.ptr());
            if (PyErr_Occurred()) {
                PyErr_Clear();
                throw py::value_error(name + " must be in [0, 2**64) (got " +
                                      std::string(py::str(v)) + ")");
            }
            return std::uint64_t(n);
        }
        case sspc::OptionType::Real:
            if (!is_int && !PyFloat_Check(v.ptr()))
                throw py::type_error(name + " must be a float (got " + type_name(v) + ")");
            return v.cast<double>();
        case sspc::OptionType::Setting:
            if (!PyUnicode_Check(v.ptr()))
                throw py::type_error(name + " must be a str (got " + type_name(v) + ")");
            return std::string(py::str(v));
    }
    throw py::type_error(name + " has an unknown type");
}

void set(sspc::Options& o, const sspc::OptionInfo& info, py::handle v) {
    if (std::string problem = sspc::set_option(o, info, option_value(info, v)); !problem.empty())
        throw py::value_error(std::string(info.name) + " " + problem);
}

py::object get(const sspc::Options& o, const sspc::OptionInfo& info) {
    return std::visit([](const auto& v) { return to_python(sspc::Record(v)); },
                      sspc::get_option(o, info));
}

// "Combination window side in pixels, odd." from the table's one-line doc.
std::string sentence(std::string_view doc) {
    std::string s(doc);
    if (!s.empty()) s[0] = char(std::toupper(static_cast<unsigned char>(s[0])));
    return s + ".";
}

std::string joined(const std::vector<std::string>& names, const char* separator) {
    std::string s;
    for (const std::string& n : names) s += (s.empty() ? "" : separator) + n;
    return s;
}

sspc::Options preset_options(const std::string& name) {
    const std::optional<sspc::Options> o = sspc::preset(name);
    if (!o)
        throw py::value_error("unknown preset '" + name +
                              "' (have: " + joined(sspc::preset_names(), ", ") + ")");
    return *o;
}

void apply(sspc::Options& o, const py::dict& overrides) {
    for (auto [key, value] : overrides) {
        const std::string name = py::str(key);
        const sspc::OptionInfo* info = sspc::find_option(name);
        if (!info)
            throw py::type_error("unknown option '" + name +
                                 "' (options: " + joined(option_names(), ", ") + ")");
        set(o, *info, value);
    }
}

void check(const sspc::Options& o) {
    if (std::string problem = sspc::validate(o); !problem.empty())
        throw py::value_error("bad option: " + problem);
}

py::dict to_dict(const sspc::Options& o) { return to_python(sspc::options_record(o)); }

py::list option_table() {
    py::list rows;
    for (const sspc::OptionInfo& info : sspc::option_table()) {
        py::dict row;
        row["name"] = std::string(info.name);
        row["type"] = std::string(sspc::option_type_name(info.type));
        const bool ranged =
            info.type == sspc::OptionType::Int || info.type == sspc::OptionType::Real;
        row["min"] = ranged ? py::object(py::float_(info.min)) : py::object(py::none());
        row["max"] = ranged && std::isfinite(info.max) ? py::object(py::float_(info.max))
                                                       : py::object(py::none());
        row["doc"] = std::string(info.doc);
        rows.append(row);
    }
    return rows;
}

}  // namespace

const std::vector<std::string>& option_names() {
    static const std::vector<std::string> kNames = [] {
        std::vector<std::string> names;
        for (const sspc::OptionInfo& info : sspc::option_table()) names.emplace_back(info.name);
        return names;
    }();
    return kNames;
}

bool is_option_name(const std::string& name) { return sspc::find_option(name) != nullptr; }

sspc::Options options_from(py::handle base, const std::string& preset, const py::dict& overrides) {
    sspc::Options o;
    if (base.is_none())
        o = preset_options(preset);
    else if (py::isinstance<sspc::Options>(base))
        o = base.cast<sspc::Options>();
    else
        throw py::type_error("options must be an sspc.Options (got " + type_name(base) + ")");
    apply(o, overrides);
    check(o);
    return o;
}

void register_options(py::module_& m) {
    py::class_<sspc::Options> cls(
        m, "Options",
        R"doc(Every knob of the post-correction. The defaults are the paper's (the "paper" preset).

    Options(preset="paper", **overrides)

starts from a preset (see presets()) and applies overrides named like the attributes, e.g.
Options("fast", epochs=3, seed=7). Bad names raise TypeError, bad values ValueError.
Attributes may be changed afterwards; correct() validates them again.
)doc");
    cls.attr("__module__") = "sspc";
    cls.def(py::init([](const std::string& preset, py::kwargs overrides) {
                sspc::Options o = preset_options(preset);
                apply(o, overrides);
                check(o);
                return o;
            }),
            py::arg("preset") = "paper",
            "Options(preset=\"paper\", **overrides)\n\nOptions of preset `preset` with keyword "
            "overrides applied; TypeError for an unknown name or a wrong type, ValueError for an "
            "unknown preset or a bad value.");
    for (const sspc::OptionInfo& info : sspc::option_table())
        cls.def_property(
            std::string(info.name).c_str(),
            [p = &info](const sspc::Options& o) { return get(o, *p); },
            [p = &info](sspc::Options& o, py::handle v) { set(o, *p, v); },
            sentence(info.doc).c_str());
    cls.def_property_readonly(
        "preset", [](const sspc::Options& o) { return o.preset; },
        "The preset these options started from (recorded in reports).");
    cls.def(
        "validate", [](const sspc::Options& o) { check(o); },
        "validate() -> None\n\nRaises ValueError naming the first bad option, e.g. 'bad option: "
        "window must be odd (got 4)'.");
    cls.def("to_dict", &to_dict,
            "to_dict() -> dict\n\nThe options as a dict {'preset': ..., 'setting': ..., ...}; "
            "Options(**d) rebuilds them.");
    cls.def(
        "copy", [](const sspc::Options& o) { return o; },
        "copy() -> Options\n\nA copy of the options.");
    cls.def("__copy__", [](const sspc::Options& o) { return o; });
    cls.def("__deepcopy__", [](const sspc::Options& o, py::handle) { return o; });
    cls.def("__eq__", [](const sspc::Options& a, py::handle b) -> py::object {
        if (!py::isinstance<sspc::Options>(b))
            return py::reinterpret_borrow<py::object>(Py_NotImplemented);
        return py::bool_(to_dict(a).equal(to_dict(b.cast<sspc::Options>())));
    });
    cls.attr("__hash__") = py::none();
    cls.def("__repr__", [](const sspc::Options& o) {
        std::string s = "Options(";
        bool first = true;
        for (auto [key, value] : to_dict(o)) {
            s += std::string(first ? "" : ", ") + std::string(py::str(key)) + "=" +
                 std::string(py::repr(value));
            first = false;
        }
        return s + ")";
    });
    cls.def(py::pickle([](const sspc::Options& o) { return to_dict(o); },
                       [](const py::dict& d) {
                           py::dict overrides = d.attr("copy")();
                           const std::string preset =
                               py::str(overrides.attr("pop")("preset", "paper"));
                           sspc::Options o = preset_options(preset);
                           apply(o, overrides);
                           return o;
                       }));

    m.def(
        "presets",
        [] {
            py::dict d;
            for (const std::string& n : sspc::preset_names())
                d[py::str(n)] = sspc::preset_description(n);
            return d;
        },
        R"doc(presets() -> dict[str, str]

The presets, fastest first: {name: what it trades}, e.g.
{'fast': '5 epochs, 11x11 window, 4 hidden layers, patch stride 128: ...', 'balanced': ..., 'paper': ...}.)doc");
    m.def("option_table", &option_table,
          R"doc(option_table() -> list[dict]

Every option: {'name', 'type' ('bool', 'int', 'seed', 'float' or 'setting'), 'min', 'max'
(None where unbounded or not a number), 'doc'}, in the order of Options' attributes. The
command line spells each name with dashes; Options, correct() and correct_files() take it as
it is.)doc");
    m.def("preset", &preset_options, py::arg("name"),
          "preset(name) -> Options\n\nThe Options of preset `name` (ValueError listing the presets "
          "for an unknown name).");
}

}  // namespace sspc::python
