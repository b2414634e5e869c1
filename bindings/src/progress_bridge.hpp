// SPDX-License-Identifier: GPL-3.0-or-later
// The engine's progress hook while the GIL is released: calls the Python callback with the GIL
// held, checks for Ctrl-C, and turns either into a prompt cancellation.
#pragma once

#include <pybind11/pybind11.h>

#include <optional>

#include "sspc/sspc.hpp"

namespace sspc::python {

/// Bridges sspc::ProgressFn to a Python `progress(fraction: float, stage: str)` callback.
///
/// The core calls its hook on the thread that called it (the one that released the GIL), so
/// the hook re-acquires the GIL only for the callback and for PyErr_CheckSignals(). The run is
/// cancelled when the callback returns False (or anything false other than None), when it
/// raises, or when a signal handler raises (Ctrl-C: KeyboardInterrupt); rethrow_pending() then
/// re-raises what was raised.
///
/// Create and destroy it with the GIL held; hook() must not outlive it.
class ProgressBridge {
  public:
    /// `callback`: None or a callable. Signals are checked only on the main thread (the only
    /// one Python runs signal handlers on).
    explicit ProgressBridge(pybind11::object callback);
    ProgressBridge(const ProgressBridge&) = delete;
    ProgressBridge& operator=(const ProgressBridge&) = delete;

    /// The hook to hand the core: empty when it would do nothing (no callback, not the main
    /// thread), so that a background run never touches the GIL.
    sspc::ProgressFn hook();

    /// Whether the callback returned a false value other than None.
    bool cancelled() const { return cancelled_; }

    /// Re-raises the exception the callback or a signal handler raised, if any (GIL held).
    void rethrow_pending();

  private:
    bool call(float fraction, std::string_view stage);

    pybind11::object callback_;
    bool check_signals_ = false;
    bool cancelled_ = false;
    std::optional<pybind11::error_already_set> pending_;
};

}  // namespace sspc::python
