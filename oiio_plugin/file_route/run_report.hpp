// SPDX-License-Identifier: GPL-3.0-or-later
// The run's report: the engine's report of each view layer plus where its inputs came from
// and the metrics (the --report file, and what sspc.correct_files() returns).
#pragma once

#include <string>
#include <vector>

#include "checked_output_proxy.hpp"
#include "layer_outcome.hpp"
#include "sspc/record.hpp"

namespace sspc::file_route {

/// {"sspc_version": ..., "output": ..., "view_layers": [L, ...]} where each L is the engine's
/// Report::to_record() with "view_layer", "inputs" and (with a reference) "metrics" added.
sspc::Record run_report(const std::string& output, const std::vector<LayerOutcome>& layers);

/// Writes `text` through `file` (the file `path`). Returns false
/// with `error` naming the file on failure.
bool write_text_file(CheckedOutputProxy& file, const std::string& path, const std::string& text,
                     std::string& error);

}  // namespace sspc::file_route
