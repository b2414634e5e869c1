# SPDX-License-Identifier: GPL-3.0-or-later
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
    common.configure(scene, visibility_pass="AO", seed=3)
    ours = os.path.join(WORK, "addon", "corrected.exr")  # the folder does not exist yet
    assert bpy.ops.sspc.correct_files(seed_a=SEED_A, seed_b=SEED_B, output=ours) == \
        {"FINISHED"}
    assert addon.run_summary.last_summary.written == [(None, ours)]
    # The operator's summary carries the reference-free estimates, labelled as such.
    summary = addon.run_summary.last_summary.text()
    assert "estimated relMSE of each half alone, no reference: denoised" in summary, summary
    # An unbiased estimate of a tiny error can fall below zero: shown as ~0, not as an error.
    assert addon.run_summary.estimate_value(-0.00059) == "~0 (-0.00059)"
    assert addon.run_summary.estimate_value(0.1049) == "0.1049"

    options = addon.correction_options.correction_options(scene.sspc)
    assert options == {"preset": "fast", "threads": common.CHEAP["threads"], "epochs": 1,
                       "window": 5, "setting": "D", "seed": 3, "time_budget": 0.0,
                       "use_depth": False, "warm_start_epochs": 5, "temporal_history": True,
                       "memory_budget": 1536, "visibility_pass": "AO"}, \
        options
    args = common.CHEAP_CLI + ["--seed", "3", "--visibility-pass", "AO"]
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


def test_use_depth_reaches_the_module():
    # The panel's Use Depth once loaded no depth pass (the file route read use_depth as an
    # engine option only).
    common.configure(scene, use_depth=True)
    out = os.path.join(WORK, "depth.exr")
    assert bpy.ops.sspc.correct_files(seed_a=SEED_A, seed_b=SEED_B, output=out) == {"FINISHED"}
    layer = addon.run_summary.last_summary.last_report["view_layers"][0]
    assert layer["features"][-1] == "depth", layer["features"]
    assert "depth_a" in layer["inputs"] and "depth_b" in layer["inputs"], layer["inputs"]
    scene.sspc.use_depth = False


def test_bad_inputs_are_reported():
    for kwargs, words in (
            ({"seed_a": SEED_A, "seed_b": os.path.join(WORK, "missing.exr"),
              "output": os.path.join(WORK, "x.exr")}, "no such file"),
            ({"seed_a": SEED_A, "seed_b": SEED_B, "output": ""}, "no file given"),
            ({"seed_a": SEED_A, "seed_b": SEED_B, "output": os.path.join(WORK, "y.exr"),
              "view_layer": "NoSuchLayer"}, "NoSuchLayer")):
        try:
            bpy.ops.sspc.correct_files(**kwargs)
        except RuntimeError as e:
            assert words in str(e), (words, str(e))
        else:
            raise AssertionError("accepted %r" % kwargs)
    assert not os.path.exists(os.path.join(WORK, "y.exr"))


def test_panel_options_are_the_modules():
    import sspc
    table = addon.option_table
    assert list(table.PRESETS) == list(sspc.presets())
    for name, preset in table.PRESETS.items():
        values = sspc.preset(name).to_dict()
        del values["preset"]
        assert preset["values"] == values, name
    for name in addon.properties.ENGINE_OPTIONS:
        prop = scene.sspc.bl_rna.properties[name]
        assert any(o["name"] == name for o in sspc.option_table()), name
        assert prop.description.endswith("(engine option %s)" % name), name
        assert getattr(prop, "default", None) == getattr(sspc.preset("paper"), name), name


def test_override_starts_from_the_presets_values():
    s = common.configure(scene, preset="AUTO", use_custom=False)
    s.use_custom = True
    auto = sspc_module().preset("auto")
    assert (s.epochs, s.window, s.setting) == (auto.epochs, auto.window, auto.setting)
    s.use_custom = False


def test_every_panel_option_goes_to_the_module_by_its_name():
    s = common.configure(scene, preset="AUTO", time_budget=7.5, seed=0, use_custom=False)
    options = addon.correction_options.correction_options(s)
    assert options["time_budget"] == 7.5 and options["seed"] == 0, options
    assert "epochs" not in options  # the preset's, without Override Preset
    s.use_custom = True
    assert addon.correction_options.correction_options(s)["epochs"] == s.epochs
    s.preset, s.time_budget = common.CHEAP.get("preset", "FAST"), 0.0


def test_paper_offers_the_safety_net_the_other_presets_always_have():
    s = common.configure(scene, preset="PAPER", use_custom=False)
    assert "safety_net" not in addon.correction_options.correction_options(s)
    s.paper_safety_net = True
    assert addon.correction_options.correction_options(s)["safety_net"] is True
    out = os.path.join(WORK, "paper_net.exr")
    assert bpy.ops.sspc.correct_files(seed_a=SEED_A, seed_b=SEED_B, output=out) == {"FINISHED"}
    report = addon.run_summary.last_summary.last_report["view_layers"][0]
    assert report["options"]["safety_net"] and report["safety_net"]["tiles"] > 0, report
    s.preset = "FAST"  # its net comes with the preset, whatever the box says
    assert "safety_net" not in addon.correction_options.correction_options(s)
    s.paper_safety_net = False
    s.preset = common.CHEAP["preset"]


def test_every_panel_option_round_trips_to_the_report():
    # A value other than the paper's for each option the panel shows, through the operator
    # into the module's report.
    values = {"epochs": 2, "window": 3, "setting": "B", "time_budget": 2.5, "use_depth": True,
              "seed": 12345, "warm_start_epochs": 3, "temporal_history": False, "threads": 1,
              "memory_budget": 1}
    assert set(values) == set(addon.properties.ENGINE_OPTIONS)
    common.configure(scene, use_custom=True, **values)
    out = os.path.join(WORK, "round_trip.exr")
    assert bpy.ops.sspc.correct_files(seed_a=SEED_A, seed_b=SEED_B, output=out) == {"FINISHED"}
    used = addon.run_summary.last_summary.last_report["view_layers"][0]["options"]
    paper = sspc_module().preset("paper")
    for name, value in values.items():
        assert getattr(paper, name) != value, name
        assert used[name] == value, (name, used[name])
    common.configure(scene, use_depth=False, time_budget=0.0, seed=0, warm_start_epochs=5,
                     temporal_history=True, memory_budget=1536)


def sspc_module():
    import sspc
    return sspc


checks = common.Checks()
checks.run(test_panel_options_are_the_modules)
checks.run(test_override_starts_from_the_presets_values)
checks.run(test_every_panel_option_goes_to_the_module_by_its_name)
checks.run(test_paper_offers_the_safety_net_the_other_presets_always_have)
checks.run(test_every_panel_option_round_trips_to_the_report)
checks.run(test_same_pixels_as_the_command)
checks.run(test_use_depth_reaches_the_module)
checks.run(test_bad_inputs_are_reported)
common.disable_addon()
checks.finish()
