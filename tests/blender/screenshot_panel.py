# SPDX-License-Identifier: GPL-3.0-or-later
"""Screenshots of the add-on's panel and status bar progress in a real Blender window (not
run by ctest; look at the PNGs, commit none). Needs a display, e.g. Debian's xvfb:

    BLENDER_USER_SCRIPTS=/tmp/sspc_shot/scripts PYTHONPATH=build/python \
    xvfb-run -a -s "-screen 0 1400x1000x24" \
        blender --factory-startup --enable-event-simulate \
        --python tests/blender/screenshot_panel.py -- /tmp/sspc_shot

Writes panel.png (Properties > Render > Sampling > Render > Denoise), statusbar.png (a fake
running correction at 40 %, so the progress in the status bar shows) and running.png (a real
sspc.render_frame run through the modal operator); a second run is cancelled with a simulated
Esc and must leave no file. Prints "UI run ..." lines; a failed check shows as a Python error.
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

OUT = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "/tmp/sspc_shot"
os.makedirs(OUT, exist_ok=True)
addon = common.install_addon(OUT)
scene = common.make_scene()
scene.sspc.enabled = True
scene.render.filepath = "/tmp/renders/shot_"


def open_cycles_denoise_panel():
    """The panel is a child of Cycles' Denoise panel, which starts closed, and no Python API
    opens a panel: register Denoise again without DEFAULT_CLOSED, then the add-on's panels
    (unregistering a parent unlinks its children)."""
    denoise = bpy.types.CYCLES_RENDER_PT_sampling_render_denoise
    addon.ui.unregister()
    bpy.utils.unregister_class(denoise)
    denoise.bl_options = set()
    bpy.utils.register_class(denoise)
    addon.ui.register()


open_cycles_denoise_panel()


class FakeRun:
    fraction = 0.4

    def status_text(self):
        return "SSPC frame 1: epoch 2/5 40% (frame 1 of 3)"

    def cancel(self):
        pass


def big_area(window):
    return max(window.screen.areas, key=lambda a: a.width * a.height)


step = {"n": 0}


def tick():
    step["n"] += 1
    window = bpy.context.window_manager.windows[0]
    n = step["n"]
    if n == 1:
        window.event_simulate(type="ESC", value="PRESS")  # closes the splash screen
        area = big_area(window)  # the 3D viewport becomes a Properties editor
        area.type = "PROPERTIES"
        return 1.0
    if n == 2:  # the tabs exist once the new editor has been drawn
        big_area(window).spaces.active.context = "RENDER"
        return 1.0
    if n == 3:  # scroll past Sampling's first rows to the add-on's panel under Denoise
        area = big_area(window)
        x, y = area.x + area.width // 2, area.y + area.height // 2
        window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
        for _ in range(8):
            window.event_simulate(type="WHEELDOWNMOUSE", value="PRESS", x=x, y=y)
        return 1.0
    if n == 4:
        with bpy.context.temp_override(window=window):
            bpy.ops.screen.screenshot(filepath=os.path.join(OUT, "panel.png"))
        addon.ui.add_run(FakeRun())
        with bpy.context.temp_override(window=window):
            addon.ui.redraw_status(bpy.context)
        return 1.0
    if n == 5:
        with bpy.context.temp_override(window=window):
            bpy.ops.screen.screenshot(filepath=os.path.join(OUT, "statusbar.png"))
        addon.ui.active_runs.clear()
        # A real run through the modal operator: worker thread, status bar, then Esc.
        common.configure(scene, epochs=40, window=11, output_path=os.path.join(OUT, "ui_"))
        area = big_area(window)
        with bpy.context.temp_override(window=window, area=area):
            result = bpy.ops.sspc.render_frame("INVOKE_DEFAULT")
        assert result == {"RUNNING_MODAL"}, result
        state["phase"] = "first"
        return 0.3
    if state["phase"] == "first":
        runs = addon.ui.active_runs
        if runs and runs[0].fraction > 0.3 and not state.get("shot"):
            state["shot"] = True
            with bpy.context.temp_override(window=window):
                bpy.ops.screen.screenshot(filepath=os.path.join(OUT, "running.png"))
        if runs:
            return 0.3
        summary = addon.run_summary.last_summary
        print("UI run 1:", summary.text(), flush=True)
        assert summary.written and not summary.cancelled
        state["phase"] = "second"
        scene.frame_set(2)
        with bpy.context.temp_override(window=window, area=big_area(window)):
            assert bpy.ops.sspc.render_frame("INVOKE_DEFAULT") == {"RUNNING_MODAL"}
        return 0.3
    if state["phase"] == "second":
        runs = addon.ui.active_runs
        if runs and runs[0].fraction > 0.1 and not state.get("esc"):
            state["esc"] = True
            area = big_area(window)
            window.event_simulate(type="ESC", value="PRESS",
                                  x=area.x + 20, y=area.y + 20)
        if runs:
            return 0.3
        summary = addon.run_summary.last_summary
        print("UI run 2 (Esc):", summary.text(), flush=True)
        assert summary.cancelled and not summary.written, summary.text()
        assert sorted(os.listdir(OUT)) == sorted(
            ["panel.png", "statusbar.png", "running.png", "scripts", "sspc_blender.zip",
             "ui_0001.exr"]), os.listdir(OUT)
        print("screenshots in", OUT, flush=True)
        bpy.ops.wm.quit_blender()
        return None
    return 1.0


state = {"phase": None}
bpy.app.timers.register(tick, first_interval=2.0)
