"""sspc.correct_files on the example frame gives the same pixels as the sspc command with the
same options, seed and threads (every channel of the output, bit for bit)."""

import os
import subprocess
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

WORK = common.test_dir("correct_files")
addon = common.install_addon(WORK)
scene = bpy.context.scene
SEED_A = os.path.join(common.EXAMPLE_DIR, "example_A.exr")
SEED_B = os.path.join(common.EXAMPLE_DIR, "example_B.exr")


def test_same_pixels_as_the_command():
    common.configure(scene, visibility_pass="AO", training_seed=3)
    ours = os.path.join(WORK, "addon", "corrected.exr")  # the folder does not exist yet
    assert bpy.ops.sspc.correct_files(seed_a=SEED_A, seed_b=SEED_B, output=ours) == \
        {"FINISHED"}
    assert addon.pipeline.last_summary.written == [(None, ours)]
    # The operator's summary carries the reference-free estimates, labelled as such.
    summary = addon.pipeline.last_summary.text()
    assert "estimated relMSE per half, no reference: denoised" in summary, summary

    options = addon.pipeline.correction_options(scene.sspc)
    args = addon.pipeline.cli_arguments(options)
    assert args == ["--preset", "fast", "--threads", str(common.CHEAP["threads"]),
                    "--epochs", "1", "--window", "5", "--setting", "D", "--seed", "3",
                    "--visibility-pass", "AO"], args
    theirs = os.path.join(WORK, "cli.exr")
    cmd = [common.SSPC_CLI, SEED_A, SEED_B, "-o", theirs, "-q"] + args
    print("running", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, timeout=300)

    a, b = common.read_exr(ours), common.read_exr(theirs)
    assert set(a) == set(b), sorted(set(a) ^ set(b))
    assert "ViewLayer.SSPC.R" in a
    for name in sorted(a):
        assert np.array_equal(a[name], b[name]), "channel %s differs from the command's" % name
    seed = common.read_exr(SEED_A)
    assert not np.array_equal(a["ViewLayer.SSPC.R"], seed["Composite.Combined.R"])

    image = bpy.data.images.get("SSPC Result")
    assert image is not None and os.path.samefile(bpy.path.abspath(image.filepath), ours)


def test_bad_inputs_are_reported():
    for kwargs, words in (
            ({"seed_a": SEED_A, "seed_b": os.path.join(WORK, "missing.exr"),
              "output": os.path.join(WORK, "x.exr")}, "no such file"),
            ({"seed_a": SEED_A, "seed_b": SEED_B, "output": ""}, "no file given"),
            ({"seed_a": SEED_A, "seed_b": SEED_A, "output": os.path.join(WORK, "y.exr"),
              "view_layer": "NoSuchLayer"}, "NoSuchLayer")):
        try:
            bpy.ops.sspc.correct_files(**kwargs)
        except RuntimeError as e:
            assert words in str(e), (words, str(e))
        else:
            raise AssertionError("accepted %r" % kwargs)
    assert not os.path.exists(os.path.join(WORK, "y.exr"))


def test_panel_preset_values_are_the_modules():
    import sspc
    for name, values in addon.properties.PRESET_VALUES.items():
        options = sspc.preset(name.lower())
        assert (options.epochs, options.window, options.setting) == \
            (values["epochs"], values["window"], values["setting"]), (name, options.to_dict())
    assert set(sspc.presets()) == {n.lower() for n in addon.properties.PRESET_VALUES}


def test_time_budget_goes_to_the_module_with_the_auto_preset_only():
    s = common.configure(scene, preset="AUTO", time_budget=7.5, training_seed=0)
    options = addon.pipeline.correction_options(s)
    assert options["time_budget"] == 7.5, options
    args = addon.pipeline.cli_arguments(options)
    assert args[args.index("--time-budget") + 1] == "7.5", args
    s.preset = "PAPER"
    assert "time_budget" not in addon.pipeline.correction_options(s)
    s.preset, s.time_budget = "AUTO", 0.0
    assert "time_budget" not in addon.pipeline.correction_options(s)
    s.preset = common.CHEAP.get("preset", "FAST")


checks = common.Checks()
checks.run(test_panel_preset_values_are_the_modules)
checks.run(test_time_budget_goes_to_the_module_with_the_auto_preset_only)
checks.run(test_same_pixels_as_the_command)
checks.run(test_bad_inputs_are_reported)
common.disable_addon()
checks.finish()
