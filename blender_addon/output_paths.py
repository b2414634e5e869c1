# SPDX-License-Identifier: GPL-3.0-or-later
"""Where a frame's files go: the corrected EXR, numbered the way Blender numbers its own
multilayer EXR output (computed here rather than with RenderSettings.frame_path(), which
follows the scene's file format, because the panel shows the path while drawing, when it may
change nothing), the kept seed renders beside it, and FramePlan's private folder for the seed
renders, made in the output folder so that keeping a seed is a rename on the same file system.
"""

import os
import re
import shutil
import socket
import tempfile

import bpy

from .errors import SSPCError


def output_path(scene, settings, frame):
    """The corrected EXR of `frame`: the scene's output path (or the panel's), numbered and
    suffixed the way Blender numbers its own multilayer EXR output. Reads no more than the
    path (the panel calls it while drawing, when nothing may be written)."""
    pattern = settings.output_path.strip() or scene.render.filepath
    if not pattern:
        raise SSPCError("No output path: set Output Properties > Output or the panel's "
                        "Output Path")
    return os.path.abspath(frame_path(pattern, frame))


_HASHES = re.compile(r"#+")


def frame_path(pattern, frame):
    """Blender's rule (RenderSettings.frame_path with a multilayer EXR format): '//' is the
    .blend's folder, the last run of '#' in the file name becomes the zero-padded frame
    (else 4 digits are appended), and '.exr' is added unless the name ends with it."""
    path = bpy.path.abspath(pattern)
    head, tail = os.path.split(path)
    runs = list(_HASHES.finditer(tail))
    if runs:
        run = runs[-1]
        number = "%0*d" % (run.end() - run.start(), frame)
        tail = tail[:run.start()] + number + tail[run.end():]
    else:
        tail += "%04d" % frame
    if not tail.lower().endswith(".exr"):
        tail += ".exr"
    return os.path.join(head, tail)


def seed_keep_paths(output):
    stem = output[:-4] if output.lower().endswith(".exr") else output
    return stem + ".seed_A.exr", stem + ".seed_B.exr"


# The seed-render folder of one frame: ".sspc-<frame>-<host>-<pid>-<random>" beside the
# output, so that a later run can tell its own host's leftovers from a killed Blender.
_WORKDIR = re.compile(r"^\.sspc-(\d+)-(.+)-(\d+)-[^-]+$")


def _process_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def remove_debris(out_dir):
    """Removes the seed-render folders that runs on this host left in `out_dir` when they
    were killed (their process is gone); returns their paths. Folders of live processes, of
    other hosts (a shared disk) and anything else are not touched."""
    removed = []
    host = socket.gethostname()
    try:
        names = os.listdir(out_dir)
    except OSError:
        return removed
    for name in names:
        m = _WORKDIR.match(name)
        path = os.path.join(out_dir, name)
        if (m and m.group(2) == host and int(m.group(3)) != os.getpid()
                and not _process_alive(int(m.group(3))) and os.path.isdir(path)):
            shutil.rmtree(path, ignore_errors=True)
            removed.append(path)
    return removed


class FramePlan:
    """Everything one frame needs; workdir holds the seed renders until cleanup()."""

    def __init__(self, frame, output, route):
        self.frame = frame
        self.output = output
        self.route = route
        out_dir = os.path.dirname(output)
        try:
            os.makedirs(out_dir, exist_ok=True)
            self.removed_debris = remove_debris(out_dir)
            prefix = ".sspc-%d-%s-%d-" % (frame, socket.gethostname(), os.getpid())
            self.workdir = tempfile.mkdtemp(prefix=prefix, dir=out_dir)
        except OSError as e:
            raise SSPCError("Cannot write into the output folder %s: %s" % (out_dir, e))
        self.seed_a = os.path.join(self.workdir, "seed_A.exr")
        self.seed_b = os.path.join(self.workdir, "seed_B.exr")

    def keep_seeds(self):
        a, b = seed_keep_paths(self.output)
        os.replace(self.seed_a, a)
        os.replace(self.seed_b, b)
        return a, b

    def cleanup(self):
        if self.workdir and os.path.isdir(self.workdir):
            shutil.rmtree(self.workdir, ignore_errors=True)
        self.workdir = None
