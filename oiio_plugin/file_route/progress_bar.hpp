// SPDX-License-Identifier: GPL-3.0-or-later
// Progress on stderr: a redrawn one-line bar on a terminal, plain lines in a log or a pipe.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

namespace sspc::file_route {

/// On a terminal, draws "label [=====>    ]  45%  epoch 3/20  ETA 0:12" on stderr, redrawn at
/// most ten times a second. When stderr is a file or a pipe (a farm log, CI), writes a line
/// "sspc: label: 40% epoch 8/20, 0:03 elapsed, ETA 0:05" at every tenth of the work instead.
/// Silent when asked (-q).
class ProgressBar {
  public:
    /// `enabled` false (e.g. -q) keeps it silent.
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
    bool terminal_;
    bool drawn_ = false;
    int last_tenth_ = -1;  // the last tenth written as a line (not on a terminal)
    std::string label_;
    std::chrono::steady_clock::time_point start_;
    std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace sspc::file_route
