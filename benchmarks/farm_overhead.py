# SPDX-License-Identifier: GPL-3.0-or-later
"""What a Slurm job graph (blender_addon/farm.py) costs beside the work: the overhead of a
task (the scheduler and a Blender start) against the correction, and how the chunk size
trades it. On a one-node cluster on 127.0.0.1 (tests/farm/loopback_slurm.py; as root, with
munge and slurm-wlm installed), with Debian's Blender running the tasks:

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/farm_overhead.py [--frames 8]
        [--size 128] [--samples 32] [--preset fast] [-o benchmarks/farm_overhead.md]

Measured: the single-machine route (cli.py --frames) on the same frames; one Blender start
that does no work (a task whose frames are all done), median of 5; and per chunk size the
graph's wall time from submit.sh to the last task's end, both fresh and resubmitted when
everything is done (pure overhead: every task starts Blender and skips).
"""

import argparse
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "tests", "farm"))
from loopback_slurm import LoopbackCluster  # noqa: E402

CLI = os.path.join(REPO, "blender_addon", "cli.py")


def blender(*args):
    """Runs Blender headless; returns (wall seconds, what it printed)."""
    cmd = ["blender", "-b", "--factory-startup"] + list(args)
    start = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit("%s failed:\n%s" % (" ".join(cmd), p.stderr[-2000:]))
    return time.monotonic() - start, p.stdout


def graph_seconds(cluster, submit):
    start = time.monotonic()
    subprocess.run(["bash", submit], check=True, capture_output=True, env=cluster.env)
    cluster.wait_until_idle(1800)
    return time.monotonic() - start


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=8)
    p.add_argument("--size", type=int, default=128)
    p.add_argument("--samples", type=int, default=32)
    p.add_argument("--preset", default="fast")
    p.add_argument("-o", "--output", default=os.path.join(HERE, "farm_overhead.md"))
    a = p.parse_args()
    work = tempfile.mkdtemp(prefix="sspc_farm_bench_")
    blend = os.path.join(work, "scene.blend")
    blender("--python", os.path.join(REPO, "tests", "farm", "make_scene.py"), "--", blend,
            str(a.size), str(a.samples), str(a.frames))
    frames = "1-%d" % a.frames
    options = ["--preset", a.preset]
    direct, printed = blender(blend, "-P", CLI, "--", "--frames", frames, "--output",
                              os.path.join(work, "direct", "f_####"), *options)
    correction = statistics.median(
        float(t) for t in re.findall(r"corrected in ([0-9.]+) s", printed))
    # A task with nothing to do: Blender's start, the .blend, the add-on.
    idle = statistics.median(
        blender(blend, "-P", CLI, "--", "--stage", "A", "--frames", "1", "--output",
                os.path.join(work, "direct", "f_####"), *options)[0] for _ in range(5))
    rows = []
    with LoopbackCluster(tempfile.mkdtemp(prefix="sspc_slurm_")) as cluster:
        for chunk in sorted({c for c in (1, 2, 4) if c < a.frames} | {a.frames}):
            folder = os.path.join(work, "graph_%d" % chunk)
            blender(blend, "-P", CLI, "--", "--slurm", folder, "--frames", frames, "--chunk",
                    str(chunk), "--output", os.path.join(work, "farm_%d" % chunk, "f_####"),
                    *options)
            submit = os.path.join(folder, "submit.sh")
            fresh = graph_seconds(cluster, submit)
            again = graph_seconds(cluster, submit)
            tasks = 3 * -(-a.frames // chunk)
            rows.append((chunk, tasks, fresh, again))
            print("chunk %d: %d tasks, %.1f s, resubmitted %.1f s" % (chunk, tasks, fresh, again),
                  flush=True)
    cpu = platform.processor() or platform.machine()
    with open("/proc/cpuinfo") as f:
        model = next((line.split(":", 1)[1].strip() for line in f
                      if line.startswith("model name")), cpu)
    version = subprocess.run(["blender", "--version"], capture_output=True,
                             text=True).stdout.split()[1]
    lines = ["# The Slurm job graph's overhead (benchmarks/farm_overhead.py)", "",
             "%s, %d cores; one-node Slurm on loopback, Debian's Blender %s; %d frames of "
             "%d×%d at %d samples (two seeds of %d), preset `%s`; %s."
             % (model, os.cpu_count(), version, a.frames, a.size, a.size, a.samples,
                a.samples // 2, a.preset, time.strftime("%Y-%m-%d")), "",
             "- single machine (cli.py --frames %s, one Blender): %.1f s, %.2f s a frame"
             % (frames, direct, direct / a.frames),
             "- the correction alone (its own timer, median of the frames): %.2f s a frame"
             % correction,
             "- a task with nothing to do (Blender start, .blend, add-on; median of 5): %.2f s"
             % idle, "",
             "| frames per task | tasks | graph, fresh (s) | s a frame | resubmitted, all "
             "done (s) | overhead a task (s) |",
             "|---:|---:|---:|---:|---:|---:|"]
    for chunk, tasks, fresh, again in rows:
        lines.append("| %d | %d | %.1f | %.2f | %.1f | %.2f |"
                     % (chunk, tasks, fresh, fresh / a.frames, again, again / tasks))
    with open(a.output, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
