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
    return os.path.abspath(frame_path(output_pattern(scene, settings), frame))


def output_pattern(scene, settings):
    """The output path pattern of the corrected EXRs ('#' for the frame digits), absolute
    ('//' resolved against the .blend's folder)."""
    pattern = settings.output_path.strip() or scene.render.filepath
    if not pattern:
        raise SSPCError("No output path: set Output Properties > Output or the panel's "
                        "Output Path")
    return os.path.abspath(bpy.path.abspath(pattern))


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


#: The two halves of a frame: seed A renders with the scene's seed s, seed B with s + 1.
HALVES = ("A", "B")


def seed_keep_paths(output):
    """Where the halves of the frame whose corrected EXR is `output` are kept (Keep Seed
    Renders; a farm's render tasks put them there for its correction tasks), in HALVES
    order: "<output stem>.seed_A.exr", "<output stem>.seed_B.exr"."""
    stem = output[:-4] if output.lower().endswith(".exr") else output
    return tuple("%s.seed_%s.exr" % (stem, half) for half in HALVES)


def state_path(output):
    """Where the networks that corrected the frame whose EXR is `output` are saved (Warm
    Start), for the next frame to start from: "<output stem>.sspcstate"."""
    stem = output[:-4] if output.lower().endswith(".exr") else output
    return stem + ".sspcstate"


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
    """Everything one frame needs; workdir holds the seed renders until cleanup(). With
    `kept_seeds` (a farm's correction task) the seeds are instead the kept renders beside the
    output, made by the render tasks, and there is no workdir."""

    def __init__(self, frame, output, route, kept_seeds=False):
        self.frame = frame
        self.output = output
        self.route = route
        self.kept_seeds = kept_seeds
        self.removed_debris = []
        self.workdir = None
        if kept_seeds:
            self.seed_a, self.seed_b = seed_keep_paths(output)
            return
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

    def seed_path(self, half):
        """The seed render of `half` ("A" or "B")."""
        return (self.seed_a, self.seed_b)[HALVES.index(half)]

    def keep_seeds(self, halves=HALVES):
        """Moves the seed renders of `halves` beside the output (seed_keep_paths); a rename,
        so a kept seed is always a complete file (a plan of kept seeds has them there)."""
        kept = seed_keep_paths(self.output)
        for half in halves:
            if self.seed_path(half) != kept[HALVES.index(half)]:
                os.replace(self.seed_path(half), kept[HALVES.index(half)])

    def remove_kept_seeds(self):
        """Deletes the kept seed renders a farm's correction read (its output is written)."""
        for path in seed_keep_paths(self.output):
            if os.path.exists(path):
                os.remove(path)

    def cleanup(self):
        if self.workdir and os.path.isdir(self.workdir):
            shutil.rmtree(self.workdir, ignore_errors=True)
        self.workdir = None
