# SPDX-License-Identifier: GPL-3.0-or-later
"""The headless entries: `blender -b file.blend -P blender_addon/cli.py -- --frames 1-2 ...`
(resumable, exit codes) and `blender -b file.blend --python-expr "bpy.ops.sspc.render_frame()"`
with the add-on installed and enabled. This script saves the scene and runs those Blenders one
after the other (the outer one waits)."""

import os
import subprocess
import sys
import zipfile

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

WORK = common.test_dir("cli")
CLI = os.path.join(common.ADDON_DIR, "cli.py")
CHEAP_ARGS = ["--preset", "fast", "--epochs", "1", "--window", "5", "--threads",
              str(common.CHEAP["threads"])]

scene = common.make_scene()
BLEND = os.path.join(WORK, "scene.blend")
bpy.ops.wm.save_as_mainfile(filepath=BLEND)
common.build_compositor(scene, "PASSTHROUGH")
NO_DENOISER_BLEND = os.path.join(WORK, "no_denoiser.blend")
bpy.ops.wm.save_as_mainfile(filepath=NO_DENOISER_BLEND, copy=True)


def blender(*args, timeout=240):
    cmd = [bpy.app.binary_path, "-b", "--factory-startup"] + list(args)
    print("running", " ".join(cmd), flush=True)
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    print(p.stdout[-3000:], p.stderr[-3000:], sep="\n", flush=True)
    return p


def test_cli_frames_and_resume():
    out = os.path.join(WORK, "out")
    pattern = os.path.join(out, "f_####")
    p = blender(BLEND, "-P", CLI, "--", "--frames", "1-2", "--output", pattern, *CHEAP_ARGS)
    assert p.returncode == 0, p.returncode
    files = sorted(f for f in os.listdir(out) if f.endswith(".exr"))
    assert files == ["f_0001.exr", "f_0002.exr"], files
    # Warm start: each frame's networks beside it, for the next frame and a resumed run.
    assert sorted(os.listdir(out)) == ["f_0001.exr", "f_0001.sspcstate", "f_0002.exr",
                                       "f_0002.sspcstate"], os.listdir(out)
    assert "ViewLayer.SSPC.R" in common.read_exr(os.path.join(out, "f_0002.exr"))
    stamps = [os.stat(os.path.join(out, f)).st_mtime_ns for f in files]

    p = blender(BLEND, "-P", CLI, "--", "--frames", "1-2", "--output", pattern, *CHEAP_ARGS)
    assert p.returncode == 0, p.returncode
    assert p.stdout.count("exists, skipped") == 2, p.stdout
    assert [os.stat(os.path.join(out, f)).st_mtime_ns for f in files] == stamps


def test_cli_errors():
    p = blender(BLEND, "-P", CLI, "--", "--frames", "3-1")
    assert p.returncode == 2 and "empty range" in p.stderr, (p.returncode, p.stderr)
    p = blender(BLEND, "-P", CLI, "--", "--preset", "auto", "--time-budget", "-1")
    assert p.returncode == 2 and "--time-budget -1.0: must be in [0.0, inf]" in p.stderr, \
        (p.returncode, p.stderr)
    # The farm's flags: checked before anything is written.
    graph = os.path.join(WORK, "graph")
    for args, message in ((["--chunk", "2"], "--chunk: only with --slurm"),
                          (["--slurm", graph, "--time", "1h"], "Time limit '1h'"),
                          (["--slurm", graph, "--mem", "8 GB"], "Memory '8 GB'"),
                          (["--slurm", graph, "--chunk", "0"], "Chunk size 0"),
                          (["--slurm", graph, "--overwrite"], "--overwrite does not go with"),
                          (["--stage", "A", "--overwrite"], "--overwrite does not go with")):
        p = blender(BLEND, "-P", CLI, "--", *args)
        assert p.returncode == 2 and message in p.stderr, (args, p.returncode, p.stderr)
    assert not os.path.exists(graph)
    p = blender(NO_DENOISER_BLEND, "-P", CLI, "--", "--output",
                os.path.join(WORK, "none", "x_"), *CHEAP_ARGS)
    assert p.returncode == 1 and "No denoiser" in p.stderr, (p.returncode, p.stderr)
    assert not os.path.exists(os.path.join(WORK, "none")) or \
        os.listdir(os.path.join(WORK, "none")) == []


def test_python_expr_with_enabled_addon():
    """The add-on installed in the user scripts folder and enabled with --addons."""
    addons = os.path.join(os.environ["BLENDER_USER_SCRIPTS"], "addons")
    os.makedirs(addons, exist_ok=True)
    with zipfile.ZipFile(common.make_zip(WORK)) as z:
        z.extractall(addons)
    out = os.path.join(WORK, "expr")
    expr = ("import bpy; s = bpy.context.scene.sspc; s.preset = 'FAST'; "
            "s.use_custom = True; s.epochs = 1; s.window = 5; s.threads = %d; "
            "s.output_path = %r; bpy.ops.sspc.render_frame()"
            % (common.CHEAP["threads"], os.path.join(out, "e_")))
    p = blender(BLEND, "--addons", common.ADDON_NAME, "--python-exit-code", "1",
                "--python-expr", expr)
    assert p.returncode == 0, p.returncode
    assert os.listdir(out) == ["e_0001.exr"], os.listdir(out)


checks = common.Checks()
checks.run(test_cli_frames_and_resume)
checks.run(test_cli_errors)
checks.run(test_python_expr_with_enabled_addon)
checks.finish()
