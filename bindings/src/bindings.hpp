// SPDX-License-Identifier: GPL-3.0-or-later
// The parts of the _sspc extension module; module.cpp registers them in this order.
#pragma once

#include <pybind11/pybind11.h>

namespace sspc::python {

/// sspc.ModelState (before correct(), whose report holds one).
void register_model_state(pybind11::module_& m);
/// sspc.correct().
void register_correct(pybind11::module_& m);
/// sspc.correct_files() (raises RuntimeError when the module was built without oiio_plugin).
void register_correct_files(pybind11::module_& m);
/// The submodule sspc._sspc.metrics: relmse(), mse(), psnr(), smape().
void register_metrics(pybind11::module_& m);

}  // namespace sspc::python
