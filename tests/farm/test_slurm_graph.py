# SPDX-License-Identifier: GPL-3.0-or-later
"""The farm route on a real Slurm: a one-node cluster on 127.0.0.1 (loopback_slurm.py), a
4-frame scene (make_scene.py) written as a job graph by the add-on's command line (cli.py
--slurm) and submitted as a TD would (submit.sh). Checks that:
  - every corrected frame has the same bits in every channel as the single-machine animation
    route (cli.py --frames) with the same options, run chunk by chunk (warm start: a range's
    first frame, and so a task's, starts from scratch; the others from the frame before);
  - a render task killed while it runs leaves no seed render behind and its correction task
    never runs (aftercorr), the other chunk completes, and submitting the same graph again
    finishes only the missing frames (the done ones are left untouched);
  - the add-on's Write Slurm Job Graph operator writes the same scripts as cli.py --slurm.

    /usr/bin/python3 tests/farm/test_slurm_graph.py   (as root; ctest -L farm)

Environment: SSPC_BLENDER (a Blender executable, default `blender`), PYTHONPATH (must let
Blender import sspc), SSPC_TEST_DIR (scratch folder, default: a new temporary folder).
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import OpenImageIO as oiio

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from loopback_slurm import LoopbackCluster  # noqa: E402

REPO = os.path.dirname(os.path.dirname(HERE))
CLI = os.path.join(REPO, "blender_addon", "cli.py")
BLENDER = os.environ.get("SSPC_BLENDER", "blender")
WORK = os.environ.get("SSPC_TEST_DIR") or tempfile.mkdtemp(prefix="sspc_farm_")
CHEAP = ["--preset", "fast", "--epochs", "1", "--window", "5", "--setting", "D",
         "--threads", "1"]
FRAMES = (1, 2, 3, 4)
#: What a corrected frame leaves: its EXR and the networks saved for the next frame.
DONE = ["f_%04d.%s" % (f, ext) for f in FRAMES for ext in ("exr", "sspcstate")]
GRAPH_TIMEOUT = 300


def blender(*args):
    cmd = [BLENDER, "-b", "--factory-startup"] + list(args)
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (" ".join(cmd), p.returncode,
                                                          p.stdout[-3000:], p.stderr[-3000:]))
    return p.stdout


def channels(path):
    """{channel name: its pixels' bits} of every part of `path`, and the sspc:* metadata."""
    inp = oiio.ImageInput.open(path)
    assert inp, oiio.geterror()
    bits, meta, part = {}, {}, 0
    while inp.seek_subimage(part, 0):
        spec = inp.spec()
        pixels = inp.read_image(0, spec.nchannels, oiio.FLOAT)
        for i, name in enumerate(spec.channelnames):
            bits[name] = np.ascontiguousarray(pixels[..., i]).view(np.uint32)
        meta.update({a.name: a.value for a in spec.extra_attribs
                     if a.name.startswith("sspc:")})
        part += 1
    inp.close()
    # Names the seed files read, which lie elsewhere on each route.
    meta = {k: v for k, v in meta.items() if not k.endswith(":inputs")}
    return bits, meta


def assert_same_frames(out_dir, frames):
    for frame in frames:
        name = "f_%04d.exr" % frame
        direct_bits, direct_meta = channels(os.path.join(WORK, "direct", name))
        farm_bits, farm_meta = channels(os.path.join(out_dir, name))
        assert list(farm_bits) == list(direct_bits), (name, list(farm_bits))
        different = [c for c in direct_bits if not np.array_equal(direct_bits[c], farm_bits[c])]
        assert not different, "%s: channels %s differ from the direct run" % (name, different)
        assert farm_meta == direct_meta, (name, farm_meta, direct_meta)


def write_graph(folder, out_dir):
    text = blender(BLEND, "-P", CLI, "--", "--slurm", folder, "--chunk", "2", "--output",
                   os.path.join(out_dir, "f_####"), *CHEAP)
    assert "wrote the job graph of 4 frames" in text, text
    return os.path.join(folder, "submit.sh")


def submit(cluster, script, hold=False):
    p = subprocess.run(["bash", script] + (["--hold"] if hold else []), capture_output=True,
                       text=True, env=cluster.env)
    assert p.returncode == 0, p.stderr
    m = re.search(r"render A (\d+), render B (\d+), correction (\d+)", p.stdout)
    assert m, p.stdout
    return m.groups()


def log_text(folder, script, job, task):
    path = os.path.join(folder, "logs", "%s_%s_%d.log" % (script, job, task))
    with open(path) as f:
        return f.read()


def outputs(out_dir):
    return sorted(f for f in os.listdir(out_dir) if not f.startswith("."))


def test_graph_matches_direct_run(cluster):
    folder, out_dir = os.path.join(WORK, "graph1"), os.path.join(WORK, "farm1")
    ids = submit(cluster, write_graph(folder, out_dir))
    cluster.wait_until_idle(GRAPH_TIMEOUT)
    for job in ids:
        assert cluster.tasks(job) == {"0": "COMPLETED", "1": "COMPLETED"}, cluster.tasks(job)
    # The correction removed the seed renders it read (Keep Seed Renders is off).
    assert outputs(out_dir) == DONE, outputs(out_dir)
    assert_same_frames(out_dir, FRAMES)


def wait_for_state(cluster, job, task, state, timeout=120):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cluster.tasks(job).get(str(task)) == state:
            return
        time.sleep(0.05)
    raise AssertionError("task %s_%s never reached %s: %s" % (job, task, state,
                                                              cluster.tasks(job)))


def wait_for_log(path, text, timeout=120):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with open(path) as f:
                if text in f.read():
                    return
        except FileNotFoundError:
            pass
        time.sleep(0.02)
    raise AssertionError("%s never said %r" % (path, text))


def test_killed_render_and_resubmission(cluster):
    folder, out_dir = os.path.join(WORK, "graph2"), os.path.join(WORK, "farm2")
    script = write_graph(folder, out_dir)
    render_a, render_b, correct = submit(cluster, script, hold=True)
    # Render B first, so that its chunk-1 seeds are there for the resubmission to reuse.
    cluster.run("scontrol", "release", render_b, correct)
    wait_for_state(cluster, render_b, 1, "COMPLETED")
    cluster.run("scontrol", "release", render_a)
    # Killed while it renders frame 3 (Slurm's SIGTERM, then SIGKILL), as a node failure or
    # a time limit would.
    wait_for_log(os.path.join(folder, "logs", "render_A_%s_1.log" % render_a),
                 "frame 3: rendering seed")
    cluster.run("scancel", "%s_1" % render_a)
    cluster.wait_until_idle(GRAPH_TIMEOUT)
    assert cluster.tasks(render_a) == {"0": "COMPLETED", "1": "CANCELLED"}, \
        cluster.tasks(render_a)
    assert cluster.tasks(correct)["1"] == "CANCELLED", cluster.tasks(correct)
    assert not os.path.exists(os.path.join(folder, "logs", "correct_%s_1.log" % correct)), \
        "the correction of the killed render's chunk ran"
    # Chunk 0 is done; of chunk 1 only seed B's renders are there (no partial seed A).
    assert outputs(out_dir) == DONE[:4] + ["f_0003.seed_B.exr", "f_0004.seed_B.exr"], \
        outputs(out_dir)
    done = {f: os.stat(os.path.join(out_dir, f)).st_mtime_ns for f in DONE[:4]}

    render_a, render_b, correct = submit(cluster, script)
    cluster.wait_until_idle(GRAPH_TIMEOUT)
    for job in (render_a, render_b, correct):
        assert cluster.tasks(job) == {"0": "COMPLETED", "1": "COMPLETED"}, cluster.tasks(job)
    assert outputs(out_dir) == DONE, outputs(out_dir)
    assert {f: os.stat(os.path.join(out_dir, f)).st_mtime_ns for f in done} == done, \
        "the resubmission rewrote frames that were done"
    # Only the missing work ran: seed A of chunk 1, the correction of chunk 1.
    skipped = {(s, t): log_text(folder, s, j, t).count("exists, skipped")
               for s, j in (("render_A", render_a), ("render_B", render_b),
                            ("correct", correct)) for t in (0, 1)}
    assert skipped == {("render_A", 0): 2, ("render_A", 1): 0, ("render_B", 0): 2,
                       ("render_B", 1): 2, ("correct", 0): 2, ("correct", 1): 0}, skipped
    assert not [f for f in os.listdir(out_dir) if f.startswith(".sspc-")], \
        "the killed render's folder was not cleared: %s" % os.listdir(out_dir)
    assert_same_frames(out_dir, FRAMES)


def test_operator_writes_the_same_graph():
    cli_folder, op_folder = os.path.join(WORK, "graph_cli"), os.path.join(WORK, "graph_op")
    blender(BLEND, "-P", CLI, "--", "--slurm", cli_folder, "--chunk", "3", "--partition",
            "debug", "--time", "10", "--mem", "2G", "--cpus-per-task", "2")
    expr = ("import sys; sys.path.insert(0, %r); import blender_addon; "
            "blender_addon.register(); import bpy; f = bpy.context.scene.sspc.farm; "
            "f.folder, f.chunk, f.partition, f.time_limit, f.memory, f.cpus_per_task = "
            "%r, 3, 'debug', '10', '2G', 2; bpy.ops.wm.save_mainfile(); "
            "assert bpy.ops.sspc.write_slurm_graph() == {'FINISHED'}"
            % (REPO, op_folder))
    blender(BLEND, "--python-exit-code", "1", "--python-expr", expr)
    for script in ("render_A.sbatch", "render_B.sbatch", "correct.sbatch", "submit.sh"):
        with open(os.path.join(cli_folder, script)) as f:
            from_cli = f.read().replace(cli_folder, "FOLDER")
        with open(os.path.join(op_folder, script)) as f:
            from_operator = f.read().replace(op_folder, "FOLDER")
        assert from_operator == from_cli, (script, from_operator, from_cli)
    with open(os.path.join(cli_folder, "correct.sbatch")) as f:
        text = f.read()
    for line in ("#SBATCH --array=0-1", "#SBATCH --partition=debug", "#SBATCH --time=10",
                 "#SBATCH --mem=2G", "#SBATCH --cpus-per-task=2", " -t 2 "):
        assert line in text, (line, text)


def main():
    global BLEND
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    BLEND = os.path.join(WORK, "scene.blend")
    blender("--python", os.path.join(HERE, "make_scene.py"), "--", BLEND)
    for chunk in ("1-2", "3-4"):  # the graph's chunks (--chunk 2)
        blender(BLEND, "-P", CLI, "--", "--frames", chunk, "--output",
                os.path.join(WORK, "direct", "f_####"), *CHEAP)
    failures = 0
    # The cluster's folder is short: the munge socket's path must fit 108 bytes.
    cluster_dir = tempfile.mkdtemp(prefix="sspc_slurm_")
    try:
        with LoopbackCluster(cluster_dir) as cluster:
            for test in (test_graph_matches_direct_run, test_killed_render_and_resubmission):
                failures += run(test, cluster)
    finally:
        shutil.rmtree(cluster_dir, ignore_errors=True)
    failures += run(test_operator_writes_the_same_graph)
    print("%d failed" % failures if failures else "all passed", flush=True)
    return 1 if failures else 0


def run(test, *args):
    start = time.monotonic()
    try:
        test(*args)
    except Exception:
        import traceback
        traceback.print_exc()
        print("FAIL %s" % test.__name__, flush=True)
        return 1
    print("ok %s (%.1f s)" % (test.__name__, time.monotonic() - start), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
