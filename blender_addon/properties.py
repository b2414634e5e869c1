"""Per-scene settings (scene.sspc) and the add-on preferences."""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty,
                       PointerProperty, StringProperty)

from . import backend

# What each preset sets (the module's presets; shown when "Override Preset" is off).
PRESET_VALUES = {
    "FAST": {"epochs": 5, "window": 11, "setting": "D"},
    "BALANCED": {"epochs": 20, "window": 13, "setting": "D"},
    "PAPER": {"epochs": 20, "window": 19, "setting": "D"},
    "AUTO": {"epochs": 20, "window": 13, "setting": "D"},
}

PRESET_ITEMS = (
    ("FAST", "Fast",
     "5 epochs, 11x11 window, 4 hidden layers, a quarter of the patches: a quick "
     "correction in roughly a tenth of Paper's time"),
    ("BALANCED", "Balanced",
     "20 epochs, 13x13 window, a quarter of the patches: near Paper's accuracy in "
     "roughly a quarter of its time"),
    ("PAPER", "Paper",
     "Every official default (20 epochs, 19x19 window, 8x16 network): the best result, "
     "the slowest"),
    ("AUTO", "Auto",
     "Per frame, tries windows, network sizes and features, keeps the one with the "
     "lowest reference-free held-out error estimate and refits it on the whole frame; "
     "blends back to the denoised image wherever the correction is estimated worse"),
)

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
        name="Override Preset",
        description="Use the epochs, window and combination below instead of the preset's",
        default=False)
    epochs: IntProperty(
        name="Epochs", default=10, min=0, soft_max=50, max=1000,
        description="Passes over the frame's training patches; the correction time grows "
                    "linearly with it")
    window: IntProperty(
        name="Window", default=15, min=1, max=63, update=_odd_window,
        description="Side of the combination window in pixels (odd); the time grows with "
                    "its square")
    setting: EnumProperty(
        name="Combination", items=SETTING_ITEMS, default="D",
        description="Which combination function the network drives")
    time_budget: FloatProperty(
        name="Time Budget", default=0.0, min=0.0, soft_max=600.0, unit="TIME_ABSOLUTE",
        description="Auto preset only: seconds per frame the search over models may take; "
                    "candidates that would not fit are skipped (0: no limit)")
    visibility_pass: EnumProperty(
        name="Visibility",
        items=(("NONE", "None", "No visibility feature (fastest)"),
               ("AO", "Ambient Occlusion",
                "Render the AO pass and use it as a feature: a little more render and "
                "correction time, often better shadows")),
        default="NONE",
        description="A visibility pass used as an extra feature")
    use_depth: BoolProperty(
        name="Use Depth", default=False,
        description="Feed Denoising Depth to the network as well (slightly slower)")
    training_seed: IntProperty(
        name="Training Seed", default=0, min=0,
        description="Seed of the network initialisation and patch order (0: the module's "
                    "default); the same inputs, seed and threads give the same result")
    threads: IntProperty(
        name="Threads", default=0, min=0, max=1024,
        description="Correction threads (0: all cores)")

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
        """The epochs, window and combination the correction will use."""
        if self.use_custom:
            return {"epochs": self.epochs, "window": self.window, "setting": self.setting}
        return dict(PRESET_VALUES[self.preset])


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
