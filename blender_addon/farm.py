# SPDX-License-Identifier: GPL-3.0-or-later
"""An animation as a Slurm job graph: plain sbatch scripts a render-farm TD can read.

    render_A.sbatch   array, task i renders seed A of chunk i's frames (Blender headless)
    render_B.sbatch   the same for seed B
    correct.sbatch    array, task i corrects chunk i's frames from the two kept seed renders
    submit.sh         sbatch's the three; correction task i waits for render task i of both
                      arrays to complete successfully (--dependency=aftercorr)

Every task is a FramesRun stage of cli.py (runner.STAGES) on the saved .blend, so a frame comes
out as the single-machine route makes it. Each task skips what exists (a kept seed render, a
corrected EXR; both are renamed into place only when complete), so running submit.sh again
after a failure redoes only what is missing; a correction whose render task failed is never
run (Slurm cancels it: --kill-on-invalid-dep=yes). Logs: logs/<script>_<job>_<task>.log.
"""

import os
import re
import shlex
import subprocess
import tempfile

import bpy

from . import backend, output_paths, runner
from .errors import SSPCError

JOB_NAME = "sspc"  # the prefix of every job's name: sspc-render-A, sspc-render-B, sspc-correct


def script_name(stage):
    """The sbatch script of the array that runs `stage` (runner.STAGES)."""
    return "correct.sbatch" if stage == runner.CORRECT_STAGE else "render_%s.sbatch" % stage


SCRIPTS = tuple(script_name(stage) for stage in runner.STAGES) + ("submit.sh",)

# What sbatch accepts for --time (minutes, MM:SS, HH:MM:SS, D-HH[:MM[:SS]]) and --mem
# (a number with an optional K/M/G/T suffix), checked here so that a typo fails when the graph
# is written rather than when it is submitted.
_TIME = re.compile(r"^(\d+-)?\d+(:\d+){0,2}$")
_MEMORY = re.compile(r"^\d+[KMGT]?$")
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


def chunks_of(frames, chunk):
    """`frames` in consecutive chunks of `chunk` (>= 1) frames (the last may be shorter)."""
    return [frames[i:i + chunk] for i in range(0, len(frames), chunk)]


def frames_text(frames):
    """cli.py's --frames list for `frames`: runs of consecutive frames as "1-4", e.g. "1-4,7"."""
    parts, start = [], 0
    for i in range(1, len(frames) + 1):
        if i == len(frames) or frames[i] != frames[i - 1] + 1:
            first, last = frames[start], frames[i - 1]
            parts.append(str(first) if first == last else "%d-%d" % (first, last))
            start = i
    return ",".join(parts)


def check_settings(chunk, partition, time_limit, memory, cpus_per_task):
    """Raises SSPCError naming the setting that sbatch would refuse."""
    if chunk < 1:
        raise SSPCError("Chunk size %d: must be at least 1 frame" % chunk)
    if partition and not _NAME.match(partition):
        raise SSPCError("Partition %r: not a Slurm partition name" % partition)
    if time_limit and not _TIME.match(time_limit):
        raise SSPCError("Time limit %r: use minutes, HH:MM:SS or D-HH:MM:SS" % time_limit)
    if memory and not _MEMORY.match(memory):
        raise SSPCError("Memory %r: use a size such as 8G or 16000M" % memory)
    if cpus_per_task < 0:
        raise SSPCError("CPUs per task %d: must be 0 (the cluster's default) or more"
                        % cpus_per_task)


def task_arguments(scene, view_layer, output_pattern, module_folder, overrides=()):
    """cli.py's arguments of every task: the scene, view layer and output pattern made
    explicit, the folder of the sspc module the correction imports, and the command line's
    option overrides (`overrides`; none from the add-on's operator, whose tasks take the
    .blend's saved settings)."""
    args = ["--scene", scene.name, "--view-layer", view_layer.name, "--output", output_pattern]
    if module_folder:
        args += ["--module-path", module_folder]
    return args + list(overrides)


def _header(job_name, chunks, log, partition, time_limit, memory, cpus_per_task):
    lines = ["#SBATCH --job-name=%s" % job_name,
             "#SBATCH --array=0-%d" % (len(chunks) - 1),
             "#SBATCH --output=%s" % log]
    if partition:
        lines.append("#SBATCH --partition=%s" % partition)
    if time_limit:
        lines.append("#SBATCH --time=%s" % time_limit)
    if memory:
        lines.append("#SBATCH --mem=%s" % memory)
    if cpus_per_task:
        lines.append("#SBATCH --cpus-per-task=%d" % cpus_per_task)
    return "\n".join(lines)


def _task_script(what, stage, blend, chunks, blender, cli, task_args, header, cpus_per_task):
    command = [blender, "-b", blend]
    if cpus_per_task:  # Blender renders with every core it sees unless told
        command += ["-t", str(cpus_per_task)]
    command += ["-P", cli, "--"]
    lines = [" ".join(shlex.quote(c) for c in command),
             "--stage %s --frames \"$frames\"" % stage]
    # The task's arguments, one option (flag and value) a line.
    for arg in task_args:
        if arg.startswith("--"):
            lines.append(shlex.quote(arg))
        else:
            lines[-1] += " " + shlex.quote(arg)
    return """#!/bin/bash
# sspc job graph of %(blend)s: %(what)s.
# Task i does chunk i of the frames (chunks below); frames whose result exists are skipped.
%(header)s
set -euo pipefail
chunks=(%(chunks)s)
frames=${chunks[$SLURM_ARRAY_TASK_ID]}
exec %(command)s
""" % {"blend": blend, "what": what, "header": header, "command": " \\\n    ".join(lines),
       "chunks": " ".join(frames_text(c) for c in chunks)}


def _submit_script(blend, frames, chunks):
    lines = ["#!/bin/bash",
             "# Submits the sspc job graph of %s: frames %s in %d task%s per array."
             % (blend, frames_text(frames), len(chunks), "" if len(chunks) == 1 else "s"),
             "# Correction task i starts when render task i of both render arrays has completed",
             "# successfully (aftercorr); one whose render failed is cancelled, never run.",
             "# Run it again after a failure: tasks whose outputs exist finish at once.",
             "# Arguments go to every sbatch, e.g. --hold or --account=NAME.",
             "set -euo pipefail",
             'cd "$(dirname "$0")"']
    ids = []
    for half in runner.RENDER_STAGES:
        var = half.lower()
        ids.append("$" + var)
        lines.append('%s=$(sbatch --parsable "$@" %s)' % (var, script_name(half)))
        lines.append("%s=${%s%%%%;*}  # \"jobid;cluster\" -> jobid" % (var, var))
    lines.append('c=$(sbatch --parsable "$@" --dependency=aftercorr:%s --kill-on-invalid-dep=yes '
                 '%s)' % (":".join(ids), script_name(runner.CORRECT_STAGE)))
    lines.append("c=${c%%;*}")
    lines.append('echo "sspc: submitted %s, correction $c"'
                 % ", ".join("render %s %s" % (half, var)
                             for half, var in zip(runner.RENDER_STAGES, ids)))
    return "\n".join(lines) + "\n"


def _write_atomically(path, text, mode):
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".",
                               dir=os.path.dirname(path))
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def write_graph(folder, blend, frames, task_args, chunk=1, partition="", time_limit="",
                memory="", cpus_per_task=0, blender=""):
    """Writes the job graph of `frames` of the saved file `blend` into `folder` (made if
    needed): the SCRIPTS, and logs/ for the tasks' logs. `task_args` are the arguments of this
    add-on's cli.py every task gets (scene, view layer, output pattern, correction options);
    `blender` is the Blender the nodes run. Returns the path of submit.sh. Raises SSPCError
    naming the setting or path at fault."""
    if not blend or not os.path.isfile(blend):
        raise SSPCError("The farm renders the saved .blend file: save the scene first%s"
                        % (" (%s does not exist)" % blend if blend else ""))
    if not frames:
        raise SSPCError("No frames to render")
    if not blender:
        raise SSPCError("No Blender executable for the farm's nodes: name one (--blender)")
    check_settings(chunk, partition, time_limit, memory, cpus_per_task)
    folder = os.path.abspath(folder)
    cli = os.path.join(os.path.dirname(os.path.abspath(__file__)), "cli.py")
    try:
        os.makedirs(os.path.join(folder, "logs"), exist_ok=True)
    except OSError as e:
        raise SSPCError("Cannot create the job graph folder %s: %s" % (folder, e))
    chunks = chunks_of(list(frames), chunk)
    texts = {}
    for stage in runner.STAGES:
        script = script_name(stage)
        base = script.split(".")[0]
        header = _header("%s-%s" % (JOB_NAME, base.replace("_", "-")), chunks,
                         os.path.join(folder, "logs", base + "_%A_%a.log"), partition,
                         time_limit, memory, cpus_per_task)
        what = ("correct each frame from its two seed renders" if stage == runner.CORRECT_STAGE
                else "render seed %s of each frame" % stage)
        texts[script] = _task_script(what, stage, os.path.abspath(blend), chunks, blender, cli,
                                     list(task_args), header, cpus_per_task)
    texts["submit.sh"] = _submit_script(os.path.abspath(blend), list(frames), chunks)
    try:
        for script, text in texts.items():
            _write_atomically(os.path.join(folder, script), text, 0o755)
    except OSError as e:
        raise SSPCError("Cannot write the job graph into %s: %s" % (folder, e))
    return os.path.join(folder, "submit.sh")


def write_scene_graph(scene, view_layer, folder, frames, overrides=(), chunk=1, partition="",
                      time_limit="", memory="", cpus_per_task=0, blender=""):
    """write_graph() for `frames` of the open, saved .blend: its tasks correct `view_layer` of
    `scene` into the scene's output path with the .blend's saved settings plus `overrides`
    (cli.py flags), importing the sspc module this Blender imports; `blender` defaults to
    this Blender. Returns the path of submit.sh."""
    module = backend.get()  # the correction tasks import the module this Blender finds
    module_folder = os.path.dirname(os.path.dirname(os.path.abspath(module.__file__)))
    task_args = task_arguments(scene, view_layer,
                               output_paths.output_pattern(scene, scene.sspc), module_folder,
                               overrides)
    return write_graph(bpy.path.abspath(folder), bpy.data.filepath, frames, task_args,
                       chunk=chunk, partition=partition, time_limit=time_limit, memory=memory,
                       cpus_per_task=cpus_per_task,
                       blender=bpy.path.abspath(blender) if blender else bpy.app.binary_path)


def submit(submit_script):
    """Runs submit.sh (sbatch must be on PATH); returns what it printed. Raises SSPCError
    with sbatch's message when a submission fails."""
    try:
        p = subprocess.run(["bash", submit_script], capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise SSPCError("Cannot run %s: %s" % (submit_script, e))
    if p.returncode != 0:
        raise SSPCError("Submitting %s failed: %s" % (submit_script,
                                                      (p.stderr or p.stdout).strip()))
    return p.stdout.strip()
