// SPDX-License-Identifier: GPL-3.0-or-later
// One run of the file route, from a request to the written files: the `sspc` command's and
// sspc.correct_files()' work.
#pragma once

#include <functional>
#include <string>

#include "file_request.hpp"
#include "layer_states.hpp"
#include "reference_metrics.hpp"
#include "sspc/record.hpp"
#include "sspc/sspc.hpp"

namespace sspc::file_route {

/// Exit statuses of the command.
enum ExitCode { kExitOk = 0, kExitError = 1, kExitUsage = 2 };

/// How a caller other than main() (the Python module) takes the command's output: notes and
/// progress are handed over instead of printed. Empty members keep the command's behaviour.
struct RunHooks {
    /// Receives each note (and with -v each detail), without the "sspc: " prefix, instead of
    /// stderr. Nothing is passed with -q, as nothing is printed then.
    std::function<void(const std::string&)> message;
    /// Replaces the progress bar: the fraction done of the whole run (every view layer) and the
    /// engine's stage, prefixed "<VL>: " when several view layers are corrected. Returning false
    /// cancels the run (nothing is written).
    sspc::ProgressFn progress;
};

/// What one run did, for callers that report it themselves.
struct RunResult {
    int exit_code = kExitOk;   ///< as run_sspc(request) returns it
    std::string error;         ///< the failure, as printed after "sspc: error: "; "" on success
    bool cancelled = false;    ///< RunHooks::progress returned false (nothing written)
    bool interrupted = false;  ///< a signal arrived (interrupt_guard.hpp; nothing written)
    sspc::Record report;       ///< the run report (run_report.hpp), also without --report
    std::string metrics_text;  ///< the --reference table the command prints on stdout
    LayerStates states;        ///< the networks trained, one per view layer (--save-state's)
    std::vector<LayerImages> images;  ///< with a reference: each layer's, for the next frame
};

/// Runs the request as run_sspc(request) does but prints nothing except through `hooks`: the
/// outcome, error message and report come back in the result.
RunResult run_sspc(const FileRequest& request, const RunHooks& hooks);

/// Runs the command: loads the seeds, corrects every requested view layer, and writes the
/// output EXR (and the report, preview and saved state) atomically; with --frames, frame by
/// frame in order, each frame's outputs atomic (a failed frame stops the run, the frames
/// before it stay written), the report then {"frames": [{"frame", "report"}, ...]}. Prints errors
/// on stderr naming the file and the pass. Returns kExitOk on success, kExitUsage for inconsistent
/// arguments, kExitError for any other failure (nothing is written), 128 + signal when interrupted.
int run_sspc(const FileRequest& request);

}  // namespace sspc::file_route
