// SPDX-License-Identifier: GPL-3.0-or-later
// The `sspc` command's arguments: each request field, engine option and separate file as
// `--name-with-dashes` (booleans also as `--no-name`), the seeds as positional arguments.
#pragma once

#include <string>

#include "file_request.hpp"

namespace sspc::file_route {

/// What the command line says: the request, and the two questions only it can ask.
struct CommandLine {
    FileRequest request;
    bool help = false;     ///< -h, --help
    bool version = false;  ///< --version
};

/// Parses argv into `out`. Engine options are applied over --preset (default paper) in any
/// order and validated. Returns false with `error` naming the bad argument ("--epochs needs a
/// whole number (got 'x')").
bool parse_command_line(int argc, const char* const* argv, CommandLine& out, std::string& error);

/// The --help text, made from the option table and request_fields().
std::string usage_text();

}  // namespace sspc::file_route
