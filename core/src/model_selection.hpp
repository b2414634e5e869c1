// SPDX-License-Identifier: GPL-3.0-or-later
// The `auto` preset's search: which window, network size and features to use for this frame,
// judged by the held-out, reference-free error estimate.
#pragma once

#include <vector>

#include "model_training.hpp"
#include "sspc/report.hpp"

namespace sspc {

/// The widest window select_model() may try for these options (what the frame's extended
/// domain must allow for).
int largest_window(const Options& options);

/// Upper bound of the units of work (run_progress.hpp) select_model() reports (every
/// candidate trained).
int selection_units(const Options& options, int width, int height);

/// Trains the candidate models in a fixed order and keeps the one with the lowest held-out
/// estimate in `best`; every candidate tried (or skipped for the time budget) is appended to
/// `candidates` and `why` says what was chosen. `started` is when the run began (for
/// options.time_budget). Returns false when the run was cancelled.
bool select_model(TrainedModel& best, std::vector<CandidateModel>& candidates, std::string& why,
                  const Frame& frame, const Features& given, const Options& options,
                  Clock::time_point started, StageTimer& timer, RunProgress& progress);

}  // namespace sspc
