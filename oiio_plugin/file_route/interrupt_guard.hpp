// SPDX-License-Identifier: GPL-3.0-or-later
// Ctrl-C handling: the first signal cancels the run cleanly, a second one exits at once, and
// either way no temporary output file is left behind.
#pragma once

#include <string>

namespace sspc::file_route {

/// Installs handlers for SIGINT, SIGTERM and SIGHUP. The first signal only sets a flag (see
/// interrupt_requested()); a second one removes every registered temporary file and exits with
/// status 128 + signal. Returns nothing; installing twice is harmless.
void install_interrupt_handlers();

/// True once a signal arrived.
bool interrupt_requested();

/// The first signal that arrived, or 0.
int interrupt_signal();

/// Remembers `path` for removal on a hard interrupt. Returns a slot for
/// forget_temporary_path(), or -1 when all slots are in use (the path is then not guarded).
int guard_temporary_path(const std::string& path);

/// Stops guarding the path of `slot` (after it was renamed or removed). Ignores -1.
void forget_temporary_path(int slot);

}  // namespace sspc::file_route
