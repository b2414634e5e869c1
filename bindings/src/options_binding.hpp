// SPDX-License-Identifier: GPL-3.0-or-later
// sspc.Options, sspc.presets() and sspc.preset(): the engine's options as a Python class, and
// the keyword arguments of correct() and correct_files() that set them.
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "sspc/options.hpp"

namespace sspc::python {

/// The names of every engine option, as keyword arguments and Options attributes
/// ("setting", "window", "epochs", ...), in the order of sspc::Options.
const std::vector<std::string>& option_names();

/// Whether `name` is one of option_names().
bool is_option_name(const std::string& name);

/// The options of one call: a copy of `base` when it is an sspc.Options, else the preset named
/// `preset` (ValueError listing the presets for an unknown name); then every entry of
/// `overrides` (keyword arguments named like option_names(); TypeError for another name or a
/// value of the wrong type, ValueError for a bad value) is applied, and the result validated
/// (ValueError "bad option: window must be odd and >= 1 (got 4)"). Call with the GIL held.
sspc::Options options_from(pybind11::handle base, const std::string& preset,
                           const pybind11::dict& overrides);

/// Adds Options, presets() and preset() to `m`.
void register_options(pybind11::module_& m);

}  // namespace sspc::python
