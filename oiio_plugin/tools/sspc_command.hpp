// The `sspc` command from parsed arguments to the written files.
#pragma once

#include <functional>
#include <string>

#include "command_line.hpp"
#include "sspc/sspc.hpp"

namespace sspc::cli {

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
    int exit_code = kExitOk;   ///< as run_sspc(cl) returns it
    std::string error;         ///< the failure, as printed after "sspc: error: "; "" on success
    bool cancelled = false;    ///< RunHooks::progress returned false (nothing written)
    bool interrupted = false;  ///< a signal arrived (interrupt_guard.hpp; nothing written)
    std::string report_json;   ///< the --report document (also without --report) on success
    std::string metrics_text;  ///< the --reference table the command prints on stdout
};

/// Runs the command as run_sspc(cl) does but prints nothing except through `hooks`: the
/// outcome, error message and report come back in the result.
RunResult run_sspc(const CommandLine& cl, const RunHooks& hooks);

/// Runs the command: loads the seeds, corrects every requested view layer, and writes the
/// output EXR (and the report and preview) atomically. Prints errors on stderr naming the file
/// and the pass. Returns kExitOk on success, kExitUsage for inconsistent arguments,
/// kExitError for any other failure (nothing is written), 128 + signal when interrupted.
int run_sspc(const CommandLine& cl);

}  // namespace sspc::cli
