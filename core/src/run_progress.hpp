// SPDX-License-Identifier: GPL-3.0-or-later
// A run's progress and its cancellation, as the caller's ProgressFn sees them.
//
// Work is counted in units (an Adam step, a held-out evaluation, an inference) towards a
// total known in advance, so that the fraction is honest. A unit can take long on a large
// frame (an Adam step on 1080p: most of a second), so inside a unit the engine also passes
// checkpoints (a few patch images of a step, one layer of the network, a band of rows of the
// combination) where the caller is asked again, with the fraction so far: a cancel request is
// then obeyed within one checkpoint's work, and nothing runs after it.
#pragma once

#include <string>

#include "sspc/sspc.hpp"

namespace sspc {

class RunProgress {
  public:
    /// `report` may be empty (nothing is reported, nothing cancels); `total_units` > 0.
    RunProgress(const ProgressFn& report, int total_units) : report_(report), total_(total_units) {}

    /// Tells the caller that `stage` ("preparing", "training") begins, with the fraction so
    /// far; false when it cancelled.
    bool begin(const std::string& stage) { return ask(stage); }
    /// One unit of work done; `stage` names it ("warm-up", "epoch 3/20"). False: cancelled.
    bool unit_done(const std::string& stage) {
        ++done_;
        return ask(stage);
    }
    /// Inside a unit: asks the caller again (the last stage, the fraction so far). False:
    /// cancelled; the work in progress is then to be dropped.
    bool checkpoint() { return ask(stage_); }

  private:
    bool ask(const std::string& stage) {
        stage_ = stage;
        if (!cancelled_ && report_) {
            const float fraction = done_ >= total_ ? 1.0f : float(done_) / float(total_);
            cancelled_ = !report_(fraction, stage_);
        }
        return !cancelled_;
    }

    const ProgressFn& report_;
    int total_ = 1, done_ = 0;
    std::string stage_;
    bool cancelled_ = false;
};

}  // namespace sspc
