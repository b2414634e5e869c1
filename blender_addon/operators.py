# SPDX-License-Identifier: GPL-3.0-or-later
"""sspc.render_frame, sspc.render_animation, sspc.correct_files and sspc.cancel.

Invoked from the UI, an operator renders in the main thread, runs the correction in a worker
thread and polls it from a modal timer (progress in the status bar, Esc cancels). Executed
from a script, in background mode (-b) or from cli.py, it runs to the end in the calling
thread and prints its progress. Errors are reported as the operator's error (from a script:
RuntimeError with the message).
"""

import traceback

import bpy
from bpy.props import BoolProperty, IntProperty, StringProperty

from . import backend, farm, runner, ui
from .errors import SSPCError

_USER_ERRORS = (SSPCError, backend.ModuleMissing)


def _no_run_active(cls, context):
    if ui.active_runs:
        if hasattr(cls, "poll_message_set"):
            cls.poll_message_set("A post-correction is running (Esc cancels it)")
        return False
    return True


class _SSPCOperator:
    """Shared driving logic; subclasses define make_run(context)."""

    bl_options = {"REGISTER"}

    _run = None
    _timer = None

    ui_mode: BoolProperty(
        name="Run in Background Thread", default=False,
        options={"HIDDEN", "SKIP_SAVE"},
        description="Internal: set by invoke; run modal with a worker thread")

    @classmethod
    def poll(cls, context):
        return context.scene is not None and _no_run_active(cls, context)

    def make_run(self, context):
        raise NotImplementedError

    # -- synchronous (scripts, background mode)

    def execute(self, context):
        if self.ui_mode and not bpy.app.background:
            return self._start_modal(context)
        try:
            run = self.make_run(context)
            summary = run.run_to_end()
        except _USER_ERRORS as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        except KeyboardInterrupt:
            self.report({"WARNING"}, "SSPC: interrupted; nothing written for the current "
                                     "frame")
            return {"CANCELLED"}
        return self._finished(summary)

    def _finished(self, summary):
        if summary.cancelled:
            self.report({"WARNING"}, "SSPC: " + summary.text())
            return {"CANCELLED"}
        self.report({"INFO"}, "SSPC: " + summary.text())
        return {"FINISHED"}

    # -- modal (the UI)

    def invoke(self, context, event):
        if bpy.app.background:
            return self.execute(context)
        self.ui_mode = True
        return self.execute(context)

    def _start_modal(self, context):
        try:
            self._run = self.make_run(context)
        except _USER_ERRORS as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.2, window=context.window)
        wm.modal_handler_add(self)
        ui.add_run(self._run)
        ui.redraw_status(context)
        return {"RUNNING_MODAL"}

    def _end(self, context):
        if self._timer is not None:
            context.window_manager.event_timer_remove(self._timer)
            self._timer = None
        if self._run is not None:
            ui.remove_run(self._run)
        ui.redraw_status(context)

    def modal(self, context, event):
        run = self._run
        if event.type == "ESC" and event.value == "PRESS":
            run.cancel()
            ui.redraw_status(context)
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        try:
            state = run.step()
        except _USER_ERRORS as e:
            run.abort()
            self._end(context)
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        except Exception as e:
            traceback.print_exc()
            run.abort()
            self._end(context)
            self.report({"ERROR"}, "SSPC: unexpected error: %s" % e)
            return {"CANCELLED"}
        ui.redraw_status(context)
        if state == runner.FINISHED:
            self._end(context)
            return self._finished(run.summary)
        return {"PASS_THROUGH"}

    def cancel(self, context):
        if self._run is not None:
            self._run.abort()
        self._end(context)


# Tooltips are bl_description, one line each: Blender would show a docstring's line breaks
# and indentation as they are.

class SSPC_OT_render_frame(_SSPCOperator, bpy.types.Operator):
    bl_idname = "sspc.render_frame"
    bl_label = "Render Post-Corrected Frame"
    bl_description = ("Render the current frame twice (two seeds, half the samples each), "
                      "correct the denoised result and write a multilayer EXR with an SSPC "
                      "pass")

    def make_run(self, context):
        scene = context.scene
        return runner.FramesRun(scene, context.view_layer, [scene.frame_current],
                                overwrite=True)


class SSPC_OT_render_animation(_SSPCOperator, bpy.types.Operator):
    bl_idname = "sspc.render_animation"
    bl_label = "Render Post-Corrected Animation"
    bl_description = ("Render and correct every frame of the range, one multilayer EXR per "
                      "frame; frames whose output exists are skipped unless Overwrite is on")

    frame_start: IntProperty(name="Start", default=-1, min=-1,
                             description="First frame (-1: the scene's)")
    frame_end: IntProperty(name="End", default=-1, min=-1,
                           description="Last frame (-1: the scene's)")
    overwrite: BoolProperty(name="Overwrite", default=False,
                            description="Redo frames whose output exists (unset: the "
                                        "panel's setting)")

    def make_run(self, context):
        scene = context.scene
        frames = runner.frame_list(scene, self.frame_start, self.frame_end)
        overwrite = self.overwrite if self.properties.is_property_set("overwrite") else None
        return runner.FramesRun(scene, context.view_layer, frames, overwrite=overwrite)


class SSPC_OT_correct_files(_SSPCOperator, bpy.types.Operator):
    bl_idname = "sspc.correct_files"
    bl_label = "Post-Correct EXR Files"
    bl_description = ("Correct two existing seed renders (multilayer EXRs of the same frame "
                      "with different seeds) into a new EXR, with the panel's options")

    seed_a: StringProperty(name="Seed A", subtype="FILE_PATH",
                           description="Multilayer EXR of the first half (seed A); the "
                                       "output keeps all of its passes")
    seed_b: StringProperty(name="Seed B", subtype="FILE_PATH",
                           description="Multilayer EXR of the second half (seed B)")
    output: StringProperty(name="Output", subtype="FILE_PATH",
                           description="The corrected EXR (written when complete)")
    view_layer: StringProperty(name="View Layer", default="",
                               description="View layer to correct ('all' for every one; "
                                           "empty: the file's first)")

    def invoke(self, context, event):
        if bpy.app.background:
            return self.execute(context)
        self.ui_mode = True
        if not (self.seed_a and self.seed_b and self.output):
            return context.window_manager.invoke_props_dialog(self, width=500)
        return self.execute(context)

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "seed_a")
        layout.prop(self, "seed_b")
        layout.prop(self, "output")
        layout.prop(self, "view_layer")

    def make_run(self, context):
        return runner.FilesRun(context.scene, self.seed_a, self.seed_b, self.output,
                               self.view_layer)


class SSPC_OT_write_slurm_graph(bpy.types.Operator):
    bl_idname = "sspc.write_slurm_graph"
    bl_label = "Write Slurm Job Graph"
    bl_description = ("Write the frame range as sbatch scripts for a Slurm render farm: two "
                      "render arrays (seeds A and B) and a correction array that waits for "
                      "both, with the saved .blend's settings (Frames per Task, Partition, "
                      "...); submit.sh submits them")
    bl_options = {"REGISTER"}

    def execute(self, context):
        scene = context.scene
        f = scene.sspc.farm
        try:
            if not bpy.data.filepath or bpy.data.is_dirty:
                raise SSPCError("Save the .blend first: the farm's tasks render the file as "
                                "it is saved")
            submit = farm.write_scene_graph(
                scene, context.view_layer, f.folder, runner.frame_list(scene), chunk=f.chunk,
                partition=f.partition.strip(), time_limit=f.time_limit.strip(),
                memory=f.memory.strip(), cpus_per_task=f.cpus_per_task, blender=f.blender)
        except _USER_ERRORS as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, "SSPC: wrote the Slurm job graph; submit it with: bash %s"
                    % submit)
        return {"FINISHED"}


class SSPC_OT_cancel(bpy.types.Operator):
    bl_idname = "sspc.cancel"
    bl_label = "Cancel Post-Correction"
    bl_description = ("Cancel the running post-correction (nothing is written for the "
                      "current frame)")
    bl_options = {"INTERNAL"}

    @classmethod
    def poll(cls, context):
        return bool(ui.active_runs)

    def execute(self, context):
        for run in list(ui.active_runs):
            run.cancel()
        ui.redraw_status(context)
        return {"FINISHED"}


classes = (SSPC_OT_render_frame, SSPC_OT_render_animation, SSPC_OT_correct_files,
           SSPC_OT_write_slurm_graph, SSPC_OT_cancel)


def register():
    for c in classes:
        bpy.utils.register_class(c)


def unregister():
    for run in list(ui.active_runs):
        run.abort()
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
