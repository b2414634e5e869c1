// SPDX-License-Identifier: GPL-3.0-or-later
// sspc.ModelState: a trained network and its model, for warm-starting the next frame.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "sspc/model_state.hpp"
#include "sspc/options.hpp"

namespace py = pybind11;

namespace sspc::python {

namespace {

constexpr const char* kDoc =
    R"doc(ModelState: the network one frame's correction trained, with its model.

correct() returns it as report["model_state"]; give it to the next frame of an animation as
correct(..., warm_start=state), which then trains that network further for warm_start_epochs
epochs instead of a new one from scratch. Save it with to_bytes() (or pickle) and read it
back with ModelState.from_bytes(), e.g. to resume an interrupted animation.
)doc";

sspc::ModelState from_bytes(const py::bytes& data) {
    std::string error;
    std::optional<sspc::ModelState> s = sspc::parse_model_state(std::string(data), &error);
    if (!s) throw py::value_error("ModelState.from_bytes: " + error);
    return std::move(*s);
}

py::list feature_names(const sspc::ModelState& s) {
    py::list names;
    for (auto [on, name] : {std::pair{s.albedo, "albedo"}, std::pair{s.normal, "normal"},
                            std::pair{s.visibility, "visibility"}, std::pair{s.depth, "depth"}})
        if (on) names.append(name);
    return names;
}

}  // namespace

void register_model_state(py::module_& m) {
    py::class_<sspc::ModelState>(m, "ModelState", kDoc)
        .def_property_readonly(
            "setting",
            [](const sspc::ModelState& s) { return std::string(1, setting_name(s.setting)); },
            "the combination function, 'A'..'D'")
        .def_readonly("window", &sspc::ModelState::window, "the combination window side")
        .def_readonly("hidden_layers", &sspc::ModelState::hidden_layers)
        .def_readonly("hidden_width", &sspc::ModelState::hidden_width)
        .def_property_readonly("features", &feature_names, "the features the network reads")
        .def_readonly("frames", &sspc::ModelState::frames,
                      "frames the network was trained on (1: trained from scratch)")
        .def_readonly("adam_steps", &sspc::ModelState::adam_steps, "Adam steps so far")
        .def_property_readonly(
            "parameter_count", [](const sspc::ModelState& s) { return s.parameters.size(); },
            "weights and biases stored (the first layer's padding channels included)")
        .def("describe", &sspc::ModelState::describe,
             "describe() -> str\n\ne.g. 'setting D, window 19, 8x16 network, albedo+normal'")
        .def(
            "to_bytes", [](const sspc::ModelState& s) { return py::bytes(model_state_bytes(s)); },
            "to_bytes() -> bytes\n\nThe state in sspc's versioned binary format (with a checksum).")
        .def_static("from_bytes", &from_bytes, py::arg("data"),
                    "from_bytes(data) -> ModelState\n\nReads to_bytes()' output; ValueError "
                    "saying what is wrong for anything else (damaged, truncated, foreign).")
        .def(py::pickle([](const sspc::ModelState& s) { return py::bytes(model_state_bytes(s)); },
                        [](const py::bytes& b) { return from_bytes(b); }))
        .def("__eq__",
             [](const sspc::ModelState& a, const sspc::ModelState& b) {
                 return model_state_bytes(a) == model_state_bytes(b);
             })
        .def("__repr__", [](const sspc::ModelState& s) {
            return "<sspc.ModelState " + s.describe() + ", " + std::to_string(s.frames) +
                   " frame(s)>";
        });
}

}  // namespace sspc::python
