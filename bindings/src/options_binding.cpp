#include "options_binding.hpp"

#include <pybind11/stl.h>

#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>

namespace py = pybind11;

namespace sspc::python {

namespace {

// One engine option: its name, what it means, and how Python reads and writes it.
struct OptionField {
    const char* name;
    const char* doc;
    std::function<py::object(const sspc::Options&)> get;
    std::function<void(sspc::Options&, py::handle)> set;  // raises TypeError / ValueError
};

std::string type_name(py::handle value) {
    return py::str(py::type::handle_of(value).attr("__name__"));
}

// The shortest decimal that reads back as `v` in float precision, as a double: 0.01f is
// shown as 0.01, not 0.009999999776482582.
double shortest_double(float v) {
    char text[32];
    for (int digits = 1; digits <= 9; ++digits) {
        std::snprintf(text, sizeof text, "%.*g", digits, double(v));
        if (std::strtof(text, nullptr) == v) break;
    }
    return std::strtod(text, nullptr);
}

long long whole_number(const char* name, py::handle value) {
    if (PyBool_Check(value.ptr()) || !PyLong_Check(value.ptr()))
        throw py::type_error(std::string(name) + " must be an int (got " + type_name(value) + ")");
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
    if (overflow != 0) throw py::value_error(std::string(name) + " is out of range");
    return v;
}

OptionField int_field(const char* name, const char* doc, int sspc::Options::*member) {
    return {name, doc, [member](const sspc::Options& o) { return py::int_(o.*member); },
            [name, member](sspc::Options& o, py::handle v) {
                const long long n = whole_number(name, v);
                if (n < INT_MIN || n > INT_MAX)
                    throw py::value_error(std::string(name) + " is out of range (got " +
                                          std::to_string(n) + ")");
                o.*member = int(n);
            }};
}

OptionField bool_field(const char* name, const char* doc, bool sspc::Options::*member) {
    return {name, doc, [member](const sspc::Options& o) { return py::bool_(o.*member); },
            [name, member](sspc::Options& o, py::handle v) {
                if (!PyBool_Check(v.ptr()))
                    throw py::type_error(std::string(name) + " must be True or False (got " +
                                         type_name(v) + ")");
                o.*member = v.ptr() == Py_True;
            }};
}

const std::vector<OptionField>& fields() {
    static const std::vector<OptionField> kFields = {
        {"setting",
         "Combination function 'A'..'D' (D: the paper's Eq. 2 with cross-bilateral weights; "
         "A: Eq. 1 without weights; B: Eq. 1 with weights; C: Eq. 2 without weights).",
         [](const sspc::Options& o) {
             return py::str(std::string(1, sspc::setting_name(o.setting)));
         },
         [](sspc::Options& o, py::handle v) {
             if (!PyUnicode_Check(v.ptr()))
                 throw py::type_error("setting must be a str (got " + type_name(v) + ")");
             const std::string s = py::str(v);
             const std::optional<sspc::Setting> parsed = sspc::parse_setting(s);
             if (!parsed) throw py::value_error("setting must be A, B, C or D (got '" + s + "')");
             o.setting = *parsed;
         }},
        int_field("window", "Combination window side (odd, 1..63).", &sspc::Options::window),
        int_field("epochs", "Passes over the shuffled patch list (>= 0).", &sspc::Options::epochs),
        int_field("patch_size", "Training patch side (8..1024).", &sspc::Options::patch_size),
        int_field("patch_stride", "Training patch grid spacing (>= 1).",
                  &sspc::Options::patch_stride),
        int_field("batch_size", "Patches per Adam step (>= 1).", &sspc::Options::batch_size),
        int_field("hidden_layers", "3x3 conv + ReLU layers before the output conv (0..64).",
                  &sspc::Options::hidden_layers),
        int_field("hidden_width",
                  "Filters per hidden layer (1..256; multiples of 8 are fastest, 16: the paper).",
                  &sspc::Options::hidden_width),
        bool_field("warmup_step",
                   "The official script's extra first Adam step on 16 random patches "
                   "(the CLI's --no-warmup sets False).",
                   &sspc::Options::warmup_step),
        {"learning_rate_scale", "lr = scale * sqrt(mean((yA - yB)^2 / 4)) (0..1000).",
         [](const sspc::Options& o) { return py::float_(shortest_double(o.learning_rate_scale)); },
         [](sspc::Options& o, py::handle v) {
             if (PyBool_Check(v.ptr()) || !(PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr())))
                 throw py::type_error("learning_rate_scale must be a float (got " + type_name(v) +
                                      ")");
             o.learning_rate_scale = float(v.cast<double>());
         }},
        {"seed", "Seed of the network initialisation and the patch shuffling (>= 0).",
         [](const sspc::Options& o) { return py::int_(o.seed); },
         [](sspc::Options& o, py::handle v) {
             if (PyBool_Check(v.ptr()) || !PyLong_Check(v.ptr()))
                 throw py::type_error("seed must be an int (got " + type_name(v) + ")");
             const unsigned long long s = PyLong_AsUnsignedLongLong(v.ptr());
             if (PyErr_Occurred()) {
                 PyErr_Clear();
                 throw py::value_error("seed must be in [0, 2**64) (got " +
                                       std::string(py::str(v)) + ")");
             }
             o.seed = std::uint64_t(s);
         }},
        int_field("threads", "Worker threads (0: OpenMP's default, all cores).",
                  &sspc::Options::threads),
        bool_field("deterministic",
                   "Make the output independent of the thread count (fixed-order reductions; "
                   "costs some speed).",
                   &sspc::Options::deterministic),
        bool_field("use_albedo", "Use the albedo buffers when given (False: leave them out).",
                   &sspc::Options::use_albedo),
        bool_field("use_normal", "Use the normal buffers when given (False: leave them out).",
                   &sspc::Options::use_normal),
        bool_field("use_visibility",
                   "Use the visibility buffers when given (False: leave them out).",
                   &sspc::Options::use_visibility),
        bool_field("use_depth", "Use the depth buffers when given (False: leave them out).",
                   &sspc::Options::use_depth),
        bool_field("held_out",
                   "Train two networks on a checkerboard of patch_size tiles, each correcting "
                   "the tiles it never trained on (unbiased error estimates).",
                   &sspc::Options::held_out),
        int_field("early_stopping_patience",
                  "With held_out: stop after this many epochs without a lower held-out "
                  "estimate (0: never).",
                  &sspc::Options::early_stopping_patience),
        bool_field("safety_net",
                   "Blend each tile back towards the denoised image where that lowers the "
                   "estimated error.",
                   &sspc::Options::safety_net),
        int_field("safety_tile", "Tile side of the safety net (1..1024).",
                  &sspc::Options::safety_tile),
        bool_field("auto_select",
                   "Choose window, network size and features by the held-out estimate "
                   "(the 'auto' preset).",
                   &sspc::Options::auto_select),
        bool_field("refit",
                   "With auto_select: train the chosen model once more on every tile and output "
                   "that (in-sample estimates); False keeps the held-out networks' output.",
                   &sspc::Options::refit),
        {"time_budget", "Seconds auto_select may spend (0: no limit).",
         [](const sspc::Options& o) { return py::float_(o.time_budget); },
         [](sspc::Options& o, py::handle v) {
             if (PyBool_Check(v.ptr()) || !(PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr())))
                 throw py::type_error("time_budget must be a float (got " + type_name(v) + ")");
             o.time_budget = v.cast<double>();
         }},
    };
    return kFields;
}

const OptionField* find_field(const std::string& name) {
    for (const OptionField& f : fields())
        if (name == f.name) return &f;
    return nullptr;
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
        const OptionField* f = find_field(name);
        if (!f)
            throw py::type_error("unknown option '" + name +
                                 "' (options: " + joined(option_names(), ", ") + ")");
        f->set(o, value);
    }
}

void check(const sspc::Options& o) {
    if (std::string problem = sspc::validate(o); !problem.empty())
        throw py::value_error("bad option: " + problem);
}

py::dict to_dict(const sspc::Options& o) {
    py::dict d;
    d["preset"] = o.preset;
    for (const OptionField& f : fields()) d[f.name] = f.get(o);
    return d;
}

}  // namespace

const std::vector<std::string>& option_names() {
    static const std::vector<std::string> kNames = [] {
        std::vector<std::string> names;
        for (const OptionField& f : fields()) names.push_back(f.name);
        return names;
    }();
    return kNames;
}

bool is_option_name(const std::string& name) { return find_field(name) != nullptr; }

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
    for (const OptionField& f : fields())
        cls.def_property(
            f.name, [get = f.get](const sspc::Options& o) { return get(o); },
            [set = f.set](sspc::Options& o, py::handle v) { set(o, v); }, f.doc);
    cls.def_property_readonly(
        "preset", [](const sspc::Options& o) { return o.preset; },
        "The preset these options started from (recorded in reports).");
    cls.def(
        "validate", [](const sspc::Options& o) { check(o); },
        "validate() -> None\n\nRaises ValueError naming the first bad option, e.g. 'bad option: "
        "window must be odd "
        "and >= 1 (got 4)'.");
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
    m.def("preset", &preset_options, py::arg("name"),
          "preset(name) -> Options\n\nThe Options of preset `name` (ValueError listing the presets "
          "for an unknown name).");
}

}  // namespace sspc::python
