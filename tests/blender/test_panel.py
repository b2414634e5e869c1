# SPDX-License-Identifier: GPL-3.0-or-later
"""The panel where an artist looks and in an artist's words: under Cycles' Sampling > Render >
Denoise in Render properties (at the top level of Render properties without Cycles' panel or
with another engine); labels and tooltips without the engine's research terms, one line each;
the preset tooltips describe the presets in words; Override Preset starts from the chosen
preset's values."""

import os
import re
import sys

import bpy
import addon_utils  # noqa: I100  (after bpy, which puts it on sys.path as a module)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

WORK = common.test_dir("panel")
addon = common.install_addon(WORK)
scene = bpy.context.scene

CYCLES_DENOISE = "CYCLES_RENDER_PT_sampling_render_denoise"
PANELS = ("SSPC_PT_post_correction", "SSPC_PT_post_correction_render", "SSPC_PT_render_farm")
# The engine's and the paper's words, which an artist's panel does without.
RESEARCH_WORDS = re.compile(r"epoch|window|combination|eq\.|bandwidth|patch|stride|hidden|"
                            r"cross-bilateral|network|\bsetting [A-D]\b", re.IGNORECASE)
ENGINE_NAME = re.compile(r" \(engine (option \w+|setting [A-D])\)$")


class FakeLayout:
    """Stands in for a UILayout in background mode (nothing is drawn there): accepts every
    call and records the texts the panel would show."""

    def __init__(self, texts):
        self.__dict__["texts"] = texts

    def __setattr__(self, name, value):
        pass

    def __getattr__(self, name):
        def call(*args, **kwargs):
            if name == "label":
                self.texts.append(kwargs.get("text", args[0] if args else ""))
            elif name == "prop" and len(args) >= 2:
                owner, prop = args[:2]
                text = kwargs.get("text")
                self.texts.append(owner.bl_rna.properties[prop].name if text is None
                                  else text)
            return self
        return call


def drawn_texts(panel):
    texts = []
    fake = type("FakePanel", (), {})()
    fake.layout = FakeLayout(texts)
    panel.draw(fake, bpy.context)
    return texts


def test_panel_is_under_cycles_denoise():
    panel = bpy.types.SSPC_PT_post_correction
    parent = getattr(bpy.types, CYCLES_DENOISE)
    assert (panel.bl_space_type, panel.bl_region_type, panel.bl_context) == \
        ("PROPERTIES", "WINDOW", "render")
    assert panel.bl_parent_id == CYCLES_DENOISE, panel.bl_parent_id
    assert parent.bl_label == "Denoise" and parent.bl_context == "render"
    stand_in = bpy.types.SSPC_PT_post_correction_render
    assert (stand_in.bl_space_type, stand_in.bl_context) == ("PROPERTIES", "render")
    assert not getattr(stand_in, "bl_parent_id", "")
    # With Cycles the panel shows under Denoise only; with another engine (Cycles' panels
    # are hidden then) the top-level one stands in.
    scene.render.engine = "CYCLES"
    assert panel.poll(bpy.context) and not stand_in.poll(bpy.context)
    scene.render.engine = common.OTHER_ENGINE
    assert stand_in.poll(bpy.context) and not panel.poll(bpy.context)
    scene.render.engine = "CYCLES"


def test_panel_is_top_level_without_cycles():
    common.disable_addon()
    addon_utils.disable("cycles", default_set=False)
    try:
        assert not hasattr(bpy.types, CYCLES_DENOISE)
        addon_utils.enable(common.ADDON_NAME, default_set=True)
        panel = bpy.types.SSPC_PT_post_correction
        assert (panel.bl_space_type, panel.bl_context) == ("PROPERTIES", "render")
        assert not panel.bl_parent_id, panel.bl_parent_id
        assert panel.poll(bpy.context)
        assert not hasattr(bpy.types, "SSPC_PT_post_correction_render")  # no second one
        common.disable_addon()
        assert not any(hasattr(bpy.types, name) for name in PANELS)
    finally:
        addon_utils.enable("cycles", default_set=False)
        addon_utils.enable(common.ADDON_NAME, default_set=True)
    assert bpy.types.SSPC_PT_post_correction.bl_parent_id == CYCLES_DENOISE


def descriptions():
    """(where, text) of every tooltip the add-on registers: operators and their properties,
    panels, the scene settings and their enum items, the preferences."""
    found = []

    def of_struct(where, rna):
        for prop in rna.properties:
            if prop.identifier == "rna_type" or prop.identifier.startswith("bl_"):
                continue  # Blender's own
            found.append(("%s.%s" % (where, prop.identifier), prop.description))
            for item in getattr(prop, "enum_items", ()):
                found.append(("%s.%s.%s" % (where, prop.identifier, item.identifier),
                              item.description))

    for name in dir(bpy.ops.sspc):
        rna = getattr(bpy.ops.sspc, name).get_rna_type()
        found.append(("sspc." + name, rna.description))
        of_struct("sspc." + name, rna)
    for name in filter(lambda name: hasattr(bpy.types, name), PANELS):
        panel = getattr(bpy.types, name)
        found.append((name, getattr(panel, "bl_description", panel.__doc__ or "")))
    of_struct("scene.sspc", scene.sspc.bl_rna)
    of_struct("scene.sspc.farm", scene.sspc.farm.bl_rna)
    of_struct("preferences", bpy.context.preferences.addons[common.ADDON_NAME]
              .preferences.bl_rna)
    return found


def test_tooltips_are_one_line():
    found = descriptions()
    assert len([w for w, _ in found if w.count(".") == 1 and w.startswith("sspc.")]) >= 4
    for where, text in found:
        assert text.strip(), "%s has no tooltip" % where
        assert "\n" not in text and "  " not in text and text == text.strip(), (where, text)


def test_artists_words():
    rna = scene.sspc.bl_rna
    for prop in rna.properties:
        if prop.identifier == "rna_type":
            continue
        texts = [prop.name, ENGINE_NAME.sub("", prop.description)]
        for item in getattr(prop, "enum_items", ()):
            texts += [item.name, ENGINE_NAME.sub("", item.description)]
        for text in texts:
            assert not RESEARCH_WORDS.search(text), (prop.identifier, text)
    labels = {name: rna.properties[name].name for name in ("epochs", "window", "setting")}
    assert labels == {"epochs": "Training Passes", "window": "Filter Size",
                      "setting": "Method"}, labels
    # Each engine option keeps its name as the property's, and the tooltip names it.
    for name in addon.properties.ENGINE_OPTIONS:
        assert name in addon.option_table.OPTIONS, name
        assert rna.properties[name].description.endswith("(engine option %s)" % name), name
    # What the panel draws, for every preset, with and without Override Preset.
    s = scene.sspc
    for preset in addon.option_table.PRESETS:
        for custom in (False, True):
            s.use_custom = False
            s.preset, s.use_custom = preset.upper(), custom
            texts = drawn_texts(bpy.types.SSPC_PT_post_correction)
            assert "Preset" in texts and ("Training Passes" in texts) == custom, texts
            for text in texts:
                assert not RESEARCH_WORDS.search(text), (preset, custom, text)
    s.use_custom, s.preset = False, "BALANCED"


def test_preset_tooltips_say_what_each_preset_does():
    prop = scene.sspc.bl_rna.properties["preset"]
    assert [item.identifier.lower() for item in prop.enum_items] == \
        list(addon.option_table.PRESETS)
    # Words only: no values or names of the options that apply with Override Preset.
    tuning = re.compile(r"\d|epoch|window|setting|training pass|filter size|method|"
                        r"combination|layer|stride", re.IGNORECASE)
    for item in prop.enum_items:
        assert len(item.description) > 20, item.identifier
        assert not tuning.search(item.description), (item.identifier, item.description)
    assert not tuning.search(prop.description) and "below" not in prop.description


def test_override_starts_from_the_chosen_presets_values():
    s = scene.sspc
    tuning = addon.properties.TUNING_OPTIONS
    for preset, table in addon.option_table.PRESETS.items():
        s.use_custom = False
        s.preset = preset.upper()
        s.use_custom = True
        values = {name: getattr(s, name) for name in tuning}
        assert values == {name: table["values"][name] for name in tuning}, (preset, values)
        assert s.effective() == values
        s.epochs = 1  # an override, forgotten when Override Preset starts again
        s.use_custom = False
        assert s.effective()["epochs"] == table["values"]["epochs"]
        s.use_custom = True
        assert s.epochs == table["values"]["epochs"], preset
    s.use_custom, s.preset = False, "BALANCED"


def test_farm_panel():
    farm = bpy.types.SSPC_PT_render_farm
    assert farm.bl_parent_id == "SSPC_PT_post_correction" and farm.poll(bpy.context)
    texts = drawn_texts(farm)
    for label in ("Job Folder", "Frames per Task", "Partition", "Time Limit", "Memory",
                  "CPUs per Task", "Blender on Nodes"):
        assert label in texts, (label, texts)
    # The farm renders the .blend as saved: an unsaved scene is refused, naming the fix.
    assert not bpy.data.filepath
    try:
        bpy.ops.sspc.write_slurm_graph()
    except RuntimeError as e:
        assert "Save the .blend first" in str(e), e
    else:
        raise AssertionError("write_slurm_graph wrote a graph of an unsaved scene")


checks = common.Checks()
checks.run(test_panel_is_under_cycles_denoise)
checks.run(test_farm_panel)
checks.run(test_panel_is_top_level_without_cycles)
checks.run(test_tooltips_are_one_line)
checks.run(test_artists_words)
checks.run(test_preset_tooltips_say_what_each_preset_does)
checks.run(test_override_starts_from_the_chosen_presets_values)
common.disable_addon()
checks.finish()
