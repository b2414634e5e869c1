// The `sspc` command from parsed arguments to the written files.
#pragma once

#include "command_line.hpp"

namespace sspc::cli {

/// Exit statuses of the command.
enum ExitCode { kExitOk = 0, kExitError = 1, kExitUsage = 2 };

/// Runs the command: loads the seeds, corrects every requested view layer, and writes the
/// output EXR (and the report and preview) atomically. Prints errors on stderr naming the file
/// and the pass. Returns kExitOk on success, kExitUsage for inconsistent arguments,
/// kExitError for any other failure (nothing is written), 128 + signal when interrupted.
int run_sspc(const CommandLine& cl);

}  // namespace sspc::cli
