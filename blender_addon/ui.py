# SPDX-License-Identifier: GPL-3.0-or-later
"""The panel (Properties > Render > Sampling > Render > Denoise, beside the denoiser it
corrects), the Render menu entries and the status bar progress."""

import bpy

from . import backend, denoiser_route, output_paths, properties, seed_render
from .errors import SSPCError

active_runs = []  # runs driven by a modal operator (the status bar shows them)


def add_run(run):
    active_runs.append(run)


def remove_run(run):
    if run in active_runs:
        active_runs.remove(run)


def redraw_status(context):
    """Redraws the status bar (a global area, not in screen.areas) and the Properties
    editors (the panel lists running corrections)."""
    context = context or bpy.context
    workspace = getattr(context, "workspace", None)
    if workspace is not None and hasattr(workspace, "status_text_set_internal"):
        try:
            workspace.status_text_set_internal(None)  # clears no text of ours; redraws
        except (RuntimeError, TypeError):
            pass
    for window in context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == "PROPERTIES":
                area.tag_redraw()


def _text_bar(fraction, width=20):
    filled = int(round(max(0.0, min(1.0, fraction)) * width))
    return "[" + "|" * filled + "." * (width - filled) + "]"


def draw_status(self, context):
    """Appended to the status bar: a progress bar per running correction, Esc cancels."""
    if not active_runs:
        return
    layout = self.layout
    for run in active_runs:
        text = run.status_text() + "  (Esc: cancel)"
        row = layout.row(align=True)
        if hasattr(row, "progress"):  # Blender 4.0+
            row.progress(factor=run.fraction, type="BAR", text=text)
        else:
            row.label(text="%s %s" % (_text_bar(run.fraction), text), icon="RENDER_RESULT")
        row.operator("sspc.cancel", text="", icon="CANCEL", emboss=False)


def draw_render_menu(self, context):
    settings = getattr(context.scene, "sspc", None)
    if settings is None or not settings.enabled:
        return
    layout = self.layout
    layout.separator()
    layout.operator("sspc.render_frame", icon="RENDER_STILL")
    layout.operator("sspc.render_animation", icon="RENDER_ANIMATION")
    layout.operator("sspc.correct_files", icon="FILE_IMAGE")


def _wrapped(layout, text, icon="NONE", width=60):
    import textwrap
    col = layout.column(align=True)
    for i, line in enumerate(textwrap.wrap(text, width) or [""]):
        col.label(text=line, icon=icon if i == 0 else "BLANK1")


def preset_summary(settings):
    """The panel's line for what the chosen preset does, in the panel's words."""
    values = properties.preset_values(settings.preset)
    method = next(item[1] for item in properties.SETTING_ITEMS if item[0] == values["setting"])
    if properties.option_table.PRESETS[settings.preset.lower()]["values"]["auto_select"]:
        return "up to %d training passes, filter size chosen per frame, %s" % (
            values["epochs"], method)
    return "%d training passes, %d px filter, %s" % (values["epochs"], values["window"], method)


# Where the panel goes: under Cycles' Sampling > Render > Denoise (the same id from Blender
# 3.0 to 5.x), where the denoiser is set. Without that panel (Cycles disabled) or with another
# render engine it would vanish, so a top-level panel in Render properties stands in.
CYCLES_DENOISE_PANEL = "CYCLES_RENDER_PT_sampling_render_denoise"


def _under_cycles_denoise(context):
    """True when the panel shows under Cycles' Denoise panel (so the stand-in must not)."""
    return (SSPC_PT_post_correction.bl_parent_id == CYCLES_DENOISE_PANEL
            and hasattr(bpy.types, CYCLES_DENOISE_PANEL) and context.engine == "CYCLES")


class _PostCorrectionPanel:
    bl_label = "Self-Supervised Post-Correction"
    bl_description = "Self-supervised post-correction of the denoised render"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "render"

    @classmethod
    def poll(cls, context):
        return context.scene is not None and hasattr(context.scene, "sspc")

    def draw_header(self, context):
        self.layout.prop(context.scene.sspc, "enabled", text="")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        scene = context.scene
        s = scene.sspc
        layout.active = s.enabled

        col = layout.column()
        col.prop(s, "preset")
        col.prop(s, "use_custom")
        sub = col.column(align=True)
        if s.use_custom:
            sub.prop(s, "epochs")
            sub.prop(s, "window")
            sub.prop(s, "setting")
        else:
            split = sub.split(factor=0.4)
            row = split.row()
            row.alignment = "RIGHT"
            row.label(text="Preset Values")
            _wrapped(split, preset_summary(s), width=36)
        if s.preset == "AUTO":
            col.prop(s, "time_budget")
        if s.preset == "PAPER":
            col.prop(s, "paper_safety_net")
            if not s.paper_safety_net:
                _wrapped(col, "Paper can make a frame worse than the denoised image", width=44)
        col.prop(s, "visibility_pass")
        col.prop(s, "use_depth")

        layout.separator()
        col = layout.column()
        col.prop(s, "output_mode", text="Output")
        col.prop(s, "output_path")
        col = layout.column(heading="Files")
        col.prop(s, "overwrite")
        col.prop(s, "keep_seeds")
        col = layout.column(heading="Animation")
        col.prop(s, "warm_start")
        sub = col.column()
        sub.active = s.warm_start
        sub.prop(s, "warm_start_epochs")
        sub.prop(s, "temporal_history")
        col = layout.column(heading="Result")
        col.prop(s, "load_image")
        col.prop(s, "add_compositor_node")

        layout.separator()
        col = layout.column()
        col.prop(s, "threads")
        col.prop(s, "memory_budget")
        col.prop(s, "seed")

        # What will happen: the denoiser route, the output file, the module.
        box = layout.box()
        box.use_property_split = False
        try:
            route = denoiser_route.choose_route(scene, context.view_layer)
            _wrapped(box, "Denoiser: " + route.text, icon="CHECKMARK")
            cycles = scene.cycles
            box.label(text="Two renders: %d samples each, seeds %d and %d"
                      % (seed_render.half_samples(scene), cycles.seed, cycles.seed + 1),
                      icon="BLANK1")
        except SSPCError as e:
            _wrapped(box, str(e), icon="ERROR")
        try:
            output = output_paths.output_path(scene, s, scene.frame_current)
            box.label(text="Output: " + output, icon="FILE_IMAGE")
        except SSPCError as e:
            _wrapped(box, str(e), icon="ERROR")
        ok, text = backend.describe()
        _wrapped(box, ("Module: " if ok else "") + text, icon="CHECKMARK" if ok else "ERROR")

        col = layout.column(align=True)
        col.scale_y = 1.3
        col.operator("sspc.render_frame", icon="RENDER_STILL")
        col.operator("sspc.render_animation", icon="RENDER_ANIMATION")
        col.operator("sspc.correct_files", icon="FILE_IMAGE")
        for run in active_runs:
            row = layout.row()
            row.label(text=run.status_text(), icon="TIME")
            row.operator("sspc.cancel", text="", icon="CANCEL")


class SSPC_PT_post_correction(_PostCorrectionPanel, bpy.types.Panel):
    bl_idname = "SSPC_PT_post_correction"
    bl_parent_id = CYCLES_DENOISE_PANEL  # cleared by register() when Cycles has no such panel

    @classmethod
    def poll(cls, context):
        return super().poll(context) and (not cls.bl_parent_id or context.engine == "CYCLES")


class SSPC_PT_post_correction_render(_PostCorrectionPanel, bpy.types.Panel):
    """Stands in at the top level of Render properties where the panel under Cycles' Denoise
    does not show (another render engine; the post-correction then says it needs Cycles)."""

    bl_idname = "SSPC_PT_post_correction_render"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and not _under_cycles_denoise(context)


class SSPC_PT_render_farm(bpy.types.Panel):
    """The Slurm job graph of the frame range (farm.py), under the post-correction panel."""

    bl_idname = "SSPC_PT_render_farm"
    bl_label = "Render Farm (Slurm)"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "render"
    bl_parent_id = "SSPC_PT_post_correction"
    bl_options = {"DEFAULT_CLOSED"}

    @classmethod
    def poll(cls, context):
        return context.scene is not None and hasattr(context.scene, "sspc")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        scene = context.scene
        f = scene.sspc.farm
        layout.active = scene.sspc.enabled
        col = layout.column()
        for name in ("folder", "chunk", "partition", "time_limit", "memory", "cpus_per_task",
                     "blender"):
            col.prop(f, name)
        _wrapped(layout, "Frames %d-%d; the tasks render the saved .blend with its settings"
                 % (scene.frame_start, scene.frame_end), icon="INFO")
        layout.operator("sspc.write_slurm_graph", icon="NETWORK_DRIVE")


classes = (SSPC_PT_post_correction, SSPC_PT_post_correction_render, SSPC_PT_render_farm)


def register():
    # Registering a panel whose parent does not exist fails: without Cycles' Denoise panel
    # the panel goes to the top level of Render properties.
    parent = CYCLES_DENOISE_PANEL if hasattr(bpy.types, CYCLES_DENOISE_PANEL) else ""
    SSPC_PT_post_correction.bl_parent_id = parent
    for c in classes:
        if c is SSPC_PT_post_correction_render and not parent:
            continue  # the panel itself is at the top level
        bpy.utils.register_class(c)
    bpy.types.STATUSBAR_HT_header.append(draw_status)
    bpy.types.TOPBAR_MT_render.append(draw_render_menu)


def unregister():
    bpy.types.TOPBAR_MT_render.remove(draw_render_menu)
    bpy.types.STATUSBAR_HT_header.remove(draw_status)
    for c in reversed(classes):
        if c.is_registered:
            bpy.utils.unregister_class(c)
    active_runs.clear()
