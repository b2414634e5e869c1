# SPDX-License-Identifier: GPL-3.0-or-later
"""Cancelling a post-correction leaves no partial file (nor seed renders, nor temporary
folders) and the scene as it was: in background mode (the operator), in the worker thread the
UI uses (driven the way the modal operator drives it), and for correct_files."""

import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

WORK = common.test_dir("cancel")
addon = common.install_addon(WORK)
scene = common.make_scene()
common.configure(scene, keep_seeds=True)


def cancel_at(threshold, seen):
    def hook(job, fraction, stage):
        seen.append((fraction, stage))
        if fraction >= threshold:
            return False
        return None
    return hook


def test_operator_cancel_in_background_mode():
    out_dir = os.path.join(WORK, "operator")
    scene.sspc.output_path = os.path.join(out_dir, "c_")
    before = common.scene_state(scene)
    seen = []
    addon.jobs.progress_hooks.append(cancel_at(0.25, seen))
    try:
        result = bpy.ops.sspc.render_frame()
    finally:
        addon.jobs.progress_hooks.clear()
    assert result == {"CANCELLED"}, result
    assert seen and seen[-1][0] >= 0.25 and seen[-1][0] < 1.0, seen
    assert addon.run_summary.last_summary.cancelled
    assert addon.run_summary.last_summary.written == []
    assert os.listdir(out_dir) == [], os.listdir(out_dir)
    common.assert_state(scene, before)


def test_thread_cancel_like_the_modal_operator():
    """FramesRun.step() from a 'timer' while the correction runs in the worker thread; the
    main thread keeps running Python meanwhile (the GIL is released)."""
    out_dir = os.path.join(WORK, "thread")
    scene.sspc.output_path = os.path.join(out_dir, "t_")
    before = common.scene_state(scene)
    run = addon.runner.FramesRun(scene, scene.view_layers[0], [1, 2, 3])
    ticks, cancelled_at = 0, None
    state = run.step()  # renders frame 1 in this thread, starts its correction
    assert state == addon.runner.RUNNING
    common.assert_state(scene, before, " while the correction runs")
    assert run.job is not None and run.job._thread is not None
    deadline = time.monotonic() + 120
    while state != addon.runner.FINISHED:
        assert time.monotonic() < deadline, "the cancelled run did not finish"
        ticks += 1
        if cancelled_at is None and run.job is not None and run.job.fraction > 0:
            cancelled_at = run.job.fraction
            run.cancel()
            assert "cancelling" in run.status_text(), run.status_text()
        time.sleep(0.02)
        state = run.step()
    assert cancelled_at is not None and ticks > 2, (cancelled_at, ticks)
    assert run.summary.cancelled and run.summary.written == []
    assert not run.queue, "frames 2 and 3 should have been dropped"
    assert os.listdir(out_dir) == [], os.listdir(out_dir)
    assert addon.jobs.running() == []
    common.assert_state(scene, before)


def test_correct_files_cancel():
    out_dir = os.path.join(WORK, "files")
    os.makedirs(out_dir)
    output = os.path.join(out_dir, "corrected.exr")
    seen = []
    addon.jobs.progress_hooks.append(cancel_at(0.2, seen))
    try:
        result = bpy.ops.sspc.correct_files(
            seed_a=os.path.join(common.EXAMPLE_DIR, "example_A.exr"),
            seed_b=os.path.join(common.EXAMPLE_DIR, "example_B.exr"), output=output)
    finally:
        addon.jobs.progress_hooks.clear()
    assert result == {"CANCELLED"}, result
    assert os.listdir(out_dir) == [], os.listdir(out_dir)


checks = common.Checks()
checks.run(test_operator_cancel_in_background_mode)
checks.run(test_thread_cancel_like_the_modal_operator)
checks.run(test_correct_files_cancel)
common.disable_addon()
checks.finish()
