// SPDX-License-Identifier: GPL-3.0-or-later
// A one-line progress bar on stderr (stage, fraction, ETA) for interactive terminals.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

namespace sspc::file_route {

/// Draws "label [=====>    ]  45%  epoch 3/20  ETA 0:12" on stderr, redrawn at most ten
/// times a second. Disabled (draws nothing) when stderr is not a terminal or when asked.
class ProgressBar {
  public:
    /// `enabled` false (e.g. -q) keeps the bar silent even on a terminal.
    ProgressBar(bool enabled, std::string label);
    ~ProgressBar();

    /// Redraws with `fraction` in [0, 1] done and the engine's stage name. Returns false when
    /// the run should stop (an interrupt arrived), true otherwise: usable as sspc::ProgressFn.
    bool update(float fraction, std::string_view stage);

    /// Clears the bar's line (idempotent).
    void finish();

    /// Whether anything is drawn.
    bool enabled() const { return enabled_; }

  private:
    bool enabled_;
    bool drawn_ = false;
    std::string label_;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace sspc::file_route
