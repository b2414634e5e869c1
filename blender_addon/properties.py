# SPDX-License-Identifier: GPL-3.0-or-later
"""Per-scene settings (scene.sspc) and the add-on preferences."""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty,
                       PointerProperty, StringProperty)

from . import backend, option_table

PRESET_ITEMS = tuple((name.upper(), name.title(), preset["description"])
                     for name, preset in option_table.PRESETS.items())

SETTING_ITEMS = (
    ("A", "A", "Eq. 1 (denoised-difference form) without cross-bilateral weights: only the "
               "centre weight is learned; the cheapest, the weakest"),
    ("B", "B", "Eq. 1 with cross-bilateral weights (albedo, normal, visibility, colour "
               "bandwidths learned)"),
    ("C", "C", "Eq. 2 (per-feature slopes) without weights"),
    ("D", "D", "Eq. 2 with cross-bilateral weights: the paper's combination, the best; the "
               "combination's cost is about that of B"),
)


def _odd_window(self, context):
    if self.window % 2 == 0:
        self.window += 1


def _start_from_preset(self, context):
    """Override Preset starts from the chosen preset's values."""
    if self.use_custom:
        for name, value in preset_values(self.preset).items():
            setattr(self, name, value)


# The module's options the panel sets, with the panel's label and extras; type, range, default
# (the paper's) and tooltip come from the module's option table (option_table.py), and each
# property has the option's name. TUNING_OPTIONS go to the module only with Override Preset.
ENGINE_OPTIONS = {
    "epochs": dict(name="Epochs", soft_max=50),
    "window": dict(name="Window", update=_odd_window),
    "setting": dict(name="Combination"),
    "time_budget": dict(name="Time Budget", soft_max=600.0, unit="TIME_ABSOLUTE"),
    "use_depth": dict(name="Use Depth"),
    "seed": dict(name="Training Seed"),
    "threads": dict(name="Threads", soft_max=64),
}
TUNING_OPTIONS = ("epochs", "window", "setting")


def preset_values(preset):
    """The TUNING_OPTIONS of the add-on's preset item `preset` ("FAST", ...)."""
    values = option_table.PRESETS[preset.lower()]["values"]
    return {name: values[name] for name in TUNING_OPTIONS}


def option_property(option_name, **extra):
    """The Blender property of module option `option_name`, as the option table describes it
    (`extra`: the panel's label and the like)."""
    option = option_table.OPTIONS[option_name]
    default = option_table.PRESETS["paper"]["values"][option_name]
    doc = option["doc"][0].upper() + option["doc"][1:]
    if option["type"] == "bool":
        return BoolProperty(default=default, description=doc, **extra)
    if option["type"] == "setting":
        return EnumProperty(items=SETTING_ITEMS, default=default, description=doc, **extra)
    bounds = {"min": 0} if option["type"] == "seed" else {}
    if option["min"] is not None:
        bounds["min"] = option["min"]
    if option["max"] is not None:
        bounds["max"] = option["max"]
    if option["type"] == "float":
        return FloatProperty(default=default, description=doc, **bounds, **extra)
    bounds.setdefault("max", 2**31 - 1)  # Blender's IntProperty is 32-bit
    return IntProperty(default=default, description=doc, **bounds, **extra)


class SSPC_PG_settings(bpy.types.PropertyGroup):
    """Settings of the post-correction (scene.sspc)."""

    enabled: BoolProperty(
        name="Self-Supervised Post-Correction",
        description="Show the post-correction options and put the post-corrected render "
                    "commands into the Render menu. Post-correcting renders every frame "
                    "twice at half the samples and then trains a small network on it",
        default=False)

    preset: EnumProperty(
        name="Preset", items=PRESET_ITEMS, default="BALANCED",
        description="Starting options of the correction; the options below override it")
    use_custom: BoolProperty(
        name="Override Preset", update=_start_from_preset,
        description="Set the epochs, window and combination below instead of the preset's "
                    "(they start from the preset's)",
        default=False)
    visibility_pass: EnumProperty(
        name="Visibility",
        items=(("NONE", "None", "No visibility feature (fastest)"),
               ("AO", "Ambient Occlusion",
                "Render the AO pass and use it as a feature: a little more render and "
                "correction time, often better shadows")),
        default="NONE",
        description="A visibility pass used as an extra feature")
    output_mode: EnumProperty(
        name="Output",
        items=(("ADD_PASS", "Add SSPC Pass",
                "Write the corrected image as the pass <ViewLayer>.SSPC beside every pass "
                "of the render"),
               ("REPLACE_COMBINED", "Replace Combined",
                "Also write it into <ViewLayer>.Combined, keeping the original as "
                "Denoised (or Noisy Image)")),
        default="ADD_PASS")
    output_path: StringProperty(
        name="Output Path", subtype="FILE_PATH", default="",
        description="Where corrected EXRs go, numbered like Blender's output ('#' for the "
                    "frame digits, else 4 digits appended, .exr added). Empty: the scene's "
                    "render output path")
    overwrite: BoolProperty(
        name="Overwrite", default=False,
        description="Re-render frames whose corrected EXR already exists (off: skip them, "
                    "so an interrupted animation resumes)")
    keep_seeds: BoolProperty(
        name="Keep Seed Renders", default=False,
        description="Keep the two half-sample renders as <output>.seed_A.exr and "
                    ".seed_B.exr (twice the disk space)")
    load_image: BoolProperty(
        name="Load Result", default=True,
        description="Load the corrected EXR as the Image datablock 'SSPC Result'")
    add_compositor_node: BoolProperty(
        name="Add Compositor Node", default=False,
        description="Add an Image node 'SSPC Result' with the corrected EXR to the "
                    "compositor (with a Viewer on its SSPC output) to composite it")

    def effective(self):
        """The TUNING_OPTIONS the correction will use."""
        if self.use_custom:
            return {name: getattr(self, name) for name in TUNING_OPTIONS}
        return preset_values(self.preset)


for _name, _extra in ENGINE_OPTIONS.items():
    SSPC_PG_settings.__annotations__[_name] = option_property(_name, **_extra)


def _module_path_changed(self, context):
    backend.forget()
    backend.apply_preferences()


class SSPC_AddonPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    module_path: StringProperty(
        name="sspc Module Folder", subtype="DIR_PATH", default="",
        update=_module_path_changed,
        description="Folder that holds the sspc Python package (e.g. <build>/python), put "
                    "on sys.path. Empty: find it on sys.path / PYTHONPATH")

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "module_path")
        ok, text = backend.describe()
        col = layout.column(align=True)
        for i, line in enumerate(_wrap(text, 90)):
            col.label(text=line, icon=("CHECKMARK" if ok else "ERROR") if i == 0 else "BLANK1")


def _wrap(text, width):
    import textwrap
    return textwrap.wrap(text, width) or [""]


classes = (SSPC_PG_settings, SSPC_AddonPreferences)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.sspc = PointerProperty(type=SSPC_PG_settings)


def unregister():
    del bpy.types.Scene.sspc
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
    backend.unregister()
