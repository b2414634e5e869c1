# SPDX-License-Identifier: GPL-3.0-or-later
"""The console script `sspc` of the wheel (pyproject.toml): runs the `sspc` command.

The wheel carries the command as sspc/bin/sspc, beside the libraries auditwheel bundled for
it, and only the wheel installs this file (bindings/CMakeLists.txt): a CMake build has the
command as <build>/bin/sspc and `cmake --install` puts it on PATH itself.
"""

import os
import sys

COMMAND = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bin", "sspc")


def main():
    if not os.access(COMMAND, os.X_OK):
        sys.exit("sspc: the command %s is missing or not executable: reinstall the sspc wheel"
                 % COMMAND)
    # exec, not a child process: the command's exit status, signals (Ctrl-C) and terminal
    # (its progress bar) stay the user's.
    os.execv(COMMAND, [COMMAND] + sys.argv[1:])
