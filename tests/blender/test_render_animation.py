# SPDX-License-Identifier: GPL-3.0-or-later
"""sspc.render_animation over 3 frames writes one EXR per frame, numbered like Blender's
output, each frame after the first warm-started from the correction the frame before saved
beside its EXR; a second run skips the frames whose output exists (resumable), and renders
only a missing one, which starts from the saved correction of the frame before it;
overwrite=True redoes frames (a range of one frame starts from scratch). Warm-started frames
also blend towards the frame before's output (the temporal history, from the Vector pass the
add-on turns on for the renders)."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

WORK = common.test_dir("render_animation")
addon = common.install_addon(WORK)
scene = common.make_scene()
OUT_DIR = os.path.join(WORK, "anim")
common.configure(scene, output_path=os.path.join(OUT_DIR, "shot_###_sspc"))
OUTPUTS = [os.path.join(OUT_DIR, "shot_%03d_sspc.exr" % f) for f in (1, 2, 3)]
STATES = [p[:-4] + ".sspcstate" for p in OUTPUTS]

renders = []


def count_render(sc, *args):
    renders.append((sc.frame_current, sc.cycles.seed))


bpy.app.handlers.render_pre.append(count_render)


def warm_start_frames():
    """How many frames the last corrected frame's network had seen before it."""
    return addon.run_summary.last_summary.last_report["view_layers"][0]["warm_start_frames"]


def history_used():
    """Whether the last corrected frame blended towards the frame before's (temporal
    history: the add-on rendered the Vector pass for it)."""
    return addon.run_summary.last_summary.last_report["view_layers"][0]["temporal_history"][
        "used"]


def mtimes():
    return [os.stat(p).st_mtime_ns for p in OUTPUTS]


def test_three_frames():
    before = common.scene_state(scene)
    assert bpy.ops.sspc.render_animation() == {"FINISHED"}
    common.assert_state(scene, before)
    assert sorted(os.listdir(OUT_DIR)) == sorted(os.path.basename(p) for p in OUTPUTS + STATES), \
        os.listdir(OUT_DIR)
    assert warm_start_frames() == 2  # frame 3 from frame 2's network, which had seen frame 1
    assert history_used()
    assert not scene.view_layers[0].use_pass_vector  # turned on for the renders only
    assert renders == [(1, 7), (1, 8), (2, 7), (2, 8), (3, 7), (3, 8)], renders
    summary = addon.run_summary.last_summary
    assert [f for f, _ in summary.written] == [1, 2, 3] and summary.skipped == []
    for p in OUTPUTS:
        channels = common.read_exr(p)
        assert "ViewLayer.SSPC.R" in channels and "Composite.Combined.R" in channels


def test_second_run_skips_existing():
    stamps = mtimes()
    renders.clear()
    assert bpy.ops.sspc.render_animation() == {"FINISHED"}
    assert renders == [], renders
    assert mtimes() == stamps
    summary = addon.run_summary.last_summary
    assert summary.written == [] and [f for f, _ in summary.skipped] == [1, 2, 3]


def test_resumes_missing_frame():
    os.remove(OUTPUTS[1])
    first, last = os.stat(OUTPUTS[0]).st_mtime_ns, os.stat(OUTPUTS[2]).st_mtime_ns
    renders.clear()
    assert bpy.ops.sspc.render_animation() == {"FINISHED"}
    assert renders == [(2, 7), (2, 8)], renders
    assert os.path.isfile(OUTPUTS[1])
    assert warm_start_frames() == 1  # from frame 1's saved network
    assert history_used()  # and its saved output
    assert (os.stat(OUTPUTS[0]).st_mtime_ns, os.stat(OUTPUTS[2]).st_mtime_ns) == (first, last)


def test_overwrite_and_range():
    renders.clear()
    assert bpy.ops.sspc.render_animation(frame_start=3, frame_end=3, overwrite=True) == \
        {"FINISHED"}
    assert renders == [(3, 7), (3, 8)], renders
    assert warm_start_frames() == 0  # the first frame of its range
    assert not history_used()
    assert common.leftovers(OUT_DIR) == []


checks = common.Checks()
checks.run(test_three_frames)
checks.run(test_second_run_skips_existing)
checks.run(test_resumes_missing_frame)
checks.run(test_overwrite_and_range)
common.disable_addon()
checks.finish()
