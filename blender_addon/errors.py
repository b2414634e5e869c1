# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's own error: a problem the user has to fix (no Cycles, no denoiser, no output
path, a missing seed file, ...). Every module raises it, so it lives apart from all of them.
The operators report it as their error message (from a script: RuntimeError with the
message) and the command-line entry prints it and exits with status 1, instead of showing a
traceback as for a bug.
"""


class SSPCError(RuntimeError):
    """A problem the user has to fix (shown as the operator's error)."""
