# SPDX-License-Identifier: GPL-3.0-or-later
"""Per-scene settings (scene.sspc) and the add-on preferences."""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty,
                       PointerProperty, StringProperty)

from . import backend, compositor, option_table, result_image

# The presets in an artist's words (the option table's descriptions list engine options, and
# those apply only with Override Preset); a preset the add-on does not know yet keeps the
# table's description.
PRESET_DESCRIPTIONS = {
    "fast": "A quick correction for previews and look development: short training, a small "
            "filter; keeps the denoised image where correcting would make it worse",
    "balanced": "Close to the paper's quality in about a quarter of its time: the everyday "
                "choice; keeps the denoised image where correcting would make it worse",
    "paper": "As in the original paper: the most thorough of the fixed presets, the slowest; "
             "like the original it can make a frame worse than the denoised image (Safety "
             "Net prevents that)",
    "auto": "Tries several setups on every frame, keeps the one it estimates best and keeps "
            "the denoised image where correcting would make it worse: the safest, slower "
            "(Time Budget limits it)",
}
PRESET_ITEMS = tuple((name.upper(), name.title(),
                      PRESET_DESCRIPTIONS.get(name, preset["description"]))
                     for name, preset in option_table.PRESETS.items())

# Engine option `setting`, the combination function of docs/METHOD.md: A/B = Eq. 1 (the
# denoised image plus the neighbours' noisy-minus-denoised differences), C/D = Eq. 2 (each
# neighbour corrected by learned slopes over the denoised image, albedo and normal); B and D
# weight the neighbours by learned feature similarity (cross-bilateral), A and C do not.
SETTING_ITEMS = (
    ("A", "Simple",
     "Adds back what the denoiser removed, averaged over the filter area: the fastest, the "
     "weakest (engine setting A)"),
    ("B", "Edge-Aware",
     "Simple, with neighbours weighted by how alike their colour, albedo, normal and "
     "shadowing are, so that edges stay sharp (engine setting B)"),
    ("C", "Detail-Fitting",
     "Fits how each neighbour's colour follows the denoised image, albedo and normals, "
     "without edge weights (engine setting C)"),
    ("D", "Edge-Aware Detail-Fitting",
     "Detail-Fitting with Edge-Aware weights: the paper's method and the best, about as "
     "fast as Edge-Aware (engine setting D)"),
)


def _odd_window(self, context):
    if self.window % 2 == 0:
        self.window += 1


def _start_from_preset(self, context):
    """Override Preset starts from the chosen preset's values."""
    if self.use_custom:
        for name, value in preset_values(self.preset).items():
            setattr(self, name, value)


def _send_to_composite_changed(self, context):
    """Ticking it wires an existing result right away; unticking undoes the wiring."""
    scene = self.id_data
    if not self.add_compositor_node:
        compositor.unwire_result(scene)
        return
    image = bpy.data.images.get(result_image.RESULT_IMAGE)
    if image is not None:
        view_layer = (context.view_layer if context.scene == scene and context.view_layer
                      else scene.view_layers[0])
        compositor.wire_result(scene, image, view_layer.name)


# The module's options the panel sets, with the panel's label and tooltip (artist's words;
# the engine option is named at the end) and extras; type, range and default (the paper's)
# come from the module's option table (option_table.py), and each property has the option's
# name, so the round trip to the module is one name per option. TUNING_OPTIONS go to the
# module only with Override Preset.
ENGINE_OPTIONS = {
    "epochs": dict(name="Training Passes", soft_max=50,
                   description="How often the correction trains on the whole frame: more "
                               "passes fit closer and take longer"),
    "window": dict(name="Filter Size", update=_odd_window, subtype="PIXEL",
                   description="Width in pixels of the area each pixel is corrected from "
                               "(odd): larger draws on more neighbours and takes longer"),
    "setting": dict(name="Method",
                    description="How each pixel is corrected from its neighbourhood"),
    "time_budget": dict(name="Time Budget", soft_max=600.0, unit="TIME_ABSOLUTE",
                        description="Seconds Auto may spend per frame trying setups (0: no "
                                    "limit)"),
    "use_depth": dict(name="Use Depth",
                      description="Also use the scene's depth (Denoising Depth pass) to "
                                  "guide the correction"),
    "seed": dict(name="Training Seed",
                 description="Random seed of the training: another value gives a slightly "
                             "different result"),
    "warm_start_epochs": dict(name="Warm Training Passes", soft_max=20,
                              description="Training passes of an animation frame that starts "
                                          "from the frame before (Warm Start)"),
    "temporal_history": dict(name="Temporal History",
                             description="In an animation with Warm Start, blend each part of "
                                         "a frame towards the frame before's result, moved "
                                         "along the Vector pass (rendered for it; Cycles "
                                         "writes none with motion blur on), where that is "
                                         "estimated better: steadier frames"),
    "threads": dict(name="Threads", soft_max=64,
                    description="CPU threads of the correction (0: all cores)"),
    "memory_budget": dict(name="Memory Budget", soft_max=65536,
                          description="MiB the correction may use beside the render's passes; "
                                      "large frames are corrected in strips to stay within "
                                      "it (0: no limit)"),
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
    extra = dict(extra)
    doc = extra.pop("description", option["doc"][0].upper() + option["doc"][1:])
    doc += " (engine option %s)" % option_name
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


class SSPC_PG_farm(bpy.types.PropertyGroup):
    """The Slurm job graph the Write Slurm Job Graph operator writes (scene.sspc.farm; the
    command line's --slurm takes the same settings as flags)."""

    folder: StringProperty(
        name="Job Folder", subtype="DIR_PATH", default="//slurm/",
        description="Where the sbatch scripts and the tasks' logs go ('//': beside the .blend)")
    chunk: IntProperty(
        name="Frames per Task", default=1, min=1,
        description="Frames each render and correction task does: more frames start Blender "
                    "and wait for the scheduler less often, fewer spread wider")
    partition: StringProperty(
        name="Partition", default="",
        description="sbatch --partition of every task (empty: the cluster's default)")
    time_limit: StringProperty(
        name="Time Limit", default="",
        description="sbatch --time of every task, e.g. 30 (minutes) or 02:00:00 (empty: the "
                    "partition's)")
    memory: StringProperty(
        name="Memory", default="",
        description="sbatch --mem of every task, e.g. 8G (empty: the cluster's default)")
    cpus_per_task: IntProperty(
        name="CPUs per Task", default=0, min=0,
        description="sbatch --cpus-per-task; Blender then renders with that many threads (0: "
                    "the cluster's default)")
    blender: StringProperty(
        name="Blender on Nodes", subtype="FILE_PATH", default="",
        description="The Blender executable the nodes run (empty: this Blender)")


class SSPC_PG_settings(bpy.types.PropertyGroup):
    """Settings of the post-correction (scene.sspc)."""

    enabled: BoolProperty(
        name="Self-Supervised Post-Correction",
        description="Show the post-correction options and put the post-corrected render "
                    "commands into the Render menu. Post-correcting renders every frame "
                    "twice at half the samples and learns from the two renders how to take "
                    "the denoiser's bias out",
        default=False)

    preset: EnumProperty(
        name="Preset", items=PRESET_ITEMS, default="BALANCED",
        description="How thorough, and so how long, the correction is")
    use_custom: BoolProperty(
        name="Override Preset", update=_start_from_preset,
        description="Set the training passes, filter size and method yourself instead of "
                    "the preset's; they start from the chosen preset's values",
        default=False)
    paper_safety_net: BoolProperty(
        name="Safety Net",
        description="Keep the denoised image wherever the correction is estimated worse. The "
                    "Paper preset reproduces the original method, which can make a frame "
                    "worse than the denoised image; the other presets always have the net",
        default=False)
    visibility_pass: EnumProperty(
        name="Visibility",
        items=(("NONE", "None", "No extra pass (fastest)"),
               ("AO", "Ambient Occlusion",
                "Also render the Ambient Occlusion pass and let it guide the correction: a "
                "little more render and correction time, often better shadows")),
        default="NONE",
        description="An extra pass that tells the correction where shadows are")
    output_mode: EnumProperty(
        name="Output",
        items=(("ADD_PASS", "Add SSPC Pass",
                "Write the corrected image as the pass <ViewLayer>.SSPC beside every pass "
                "of the render"),
               ("REPLACE_COMBINED", "Replace Combined",
                "Also write it into <ViewLayer>.Combined, keeping the original as "
                "Denoised (or Noisy Image)")),
        default="ADD_PASS",
        description="Where in the corrected EXR the corrected image goes")
    output_path: StringProperty(
        name="Output Path", subtype="FILE_PATH", default="",
        description="Where corrected EXRs go, numbered like Blender's output ('#' for the "
                    "frame digits, else 4 digits appended, .exr added). Empty: the scene's "
                    "render output path")
    overwrite: BoolProperty(
        name="Overwrite", default=False,
        description="Re-render frames whose corrected EXR already exists (off: skip them, "
                    "so an interrupted animation resumes)")
    warm_start: BoolProperty(
        name="Warm Start", default=True,
        description="In an animation, each frame starts from the correction the frame before "
                    "learned (saved beside its EXR as .sspcstate) and trains only Warm "
                    "Training Passes: several times faster. Off: every frame from scratch. "
                    "A frame range's (or a farm task's) first frame always starts from "
                    "scratch")
    keep_seeds: BoolProperty(
        name="Keep Seed Renders", default=False,
        description="Keep the two half-sample renders as <output>.seed_A.exr and "
                    ".seed_B.exr (twice the disk space)")
    load_image: BoolProperty(
        name="Load Result", default=True,
        description="Load the corrected EXR as the Image datablock 'SSPC Result'")
    # The identifier predates what it does now; kept so that saved scenes keep the choice.
    add_compositor_node: BoolProperty(
        name="Send to Composite", default=False, update=_send_to_composite_changed,
        description="After a run, feed the corrected frame (Image node 'SSPC Result') into "
                    "the compositor's Composite output in place of what fed it, so that the "
                    "render shown and saved is the corrected one; later renders show this "
                    "last corrected frame until this is turned off. Turning it off puts the "
                    "previous input back and removes the node. The two seed renders always "
                    "use your own compositing")

    farm: PointerProperty(
        type=SSPC_PG_farm, name="Render Farm",
        description="How Write Slurm Job Graph splits the frame range into render-farm tasks")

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


classes = (SSPC_PG_farm, SSPC_PG_settings, SSPC_AddonPreferences)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.sspc = PointerProperty(type=SSPC_PG_settings)


def unregister():
    del bpy.types.Scene.sspc
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
    backend.unregister()
