// SPDX-License-Identifier: GPL-3.0-or-later
#include "progress_bridge.hpp"

#include <pythread.h>

#include <utility>

#include "errors.hpp"

namespace py = pybind11;

namespace sspc::python {

namespace {

bool on_main_thread() {
    const py::object main = py::module_::import("threading").attr("main_thread")();
    return py::int_(main.attr("ident")).cast<unsigned long>() == PyThread_get_thread_ident();
}

}  // namespace

ProgressBridge::ProgressBridge(py::object callback) : callback_(std::move(callback)) {
    if (!callback_.is_none() && !PyCallable_Check(callback_.ptr()))
        throw py::type_error("progress must be a callable progress(fraction, stage) or None (got " +
                             type_name(callback_) + ")");
    check_signals_ = on_main_thread();
}

sspc::ProgressFn ProgressBridge::hook() {
    if (callback_.is_none() && !check_signals_) return {};
    return [this](float fraction, std::string_view stage) { return call(fraction, stage); };
}

bool ProgressBridge::call(float fraction, std::string_view stage) {
    if (cancelled_ || pending_) return false;
    py::gil_scoped_acquire gil;
    if (check_signals_ && PyErr_CheckSignals() != 0) {
        pending_.emplace();  // fetches the error the handler raised
        return false;
    }
    if (callback_.is_none()) return true;
    try {
        const py::object result = callback_(fraction, py::str(stage.data(), stage.size()));
        if (!result.is_none()) {
            const int truth = PyObject_IsTrue(result.ptr());
            if (truth < 0) throw py::error_already_set();
            cancelled_ = truth == 0;
        }
    } catch (py::error_already_set& e) {
        pending_.emplace(std::move(e));
        return false;
    }
    return !cancelled_;
}

void ProgressBridge::rethrow_pending() {
    if (!pending_) return;
    py::error_already_set e = std::move(*pending_);
    pending_.reset();
    throw e;
}

}  // namespace sspc::python
