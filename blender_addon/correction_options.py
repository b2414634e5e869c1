# SPDX-License-Identifier: GPL-3.0-or-later
"""The keyword arguments of sspc.correct_files() from the panel's settings (scene.sspc), kept
apart from everything else so that the mapping from the add-on's settings to the module's
options lives in one place: the frame and file runs, the command-line entry (which fills the
same settings from its flags) and the tests all go through correction_options().
"""

from . import properties


def correction_options(settings, view_layer_name=None):
    """Keyword arguments of sspc.correct_files() from the panel's settings: the preset, every
    engine option of the panel by its name (the tuning ones only with Override Preset), and
    the passes and output."""
    kw = {"preset": settings.preset.lower()}
    for name in properties.ENGINE_OPTIONS:
        if settings.use_custom or name not in properties.TUNING_OPTIONS:
            kw[name] = getattr(settings, name)
    if view_layer_name:
        kw["view_layer"] = view_layer_name
    if settings.preset == "PAPER" and settings.paper_safety_net:
        kw["safety_net"] = True
    if settings.visibility_pass == "AO":
        kw["visibility_pass"] = "AO"  # the engine finds 5.0's "Ambient Occlusion" too
    if settings.output_mode == "REPLACE_COMBINED":
        kw["replace_combined"] = True
    return kw
