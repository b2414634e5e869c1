# SPDX-License-Identifier: GPL-3.0-or-later
"""Self-Supervised Post-Correction (sspc) for Blender.

Renders a frame as two halves (two Cycles seeds, half the samples each) with Denoising Data
passes, takes the denoiser output the scene already uses (Cycles' denoiser or the
compositor), and runs the `sspc` Python module on the pair in a background thread. The
corrected image is written as the pass <ViewLayer>.SSPC of a multilayer EXR that also holds
every pass of seed A.

The add-on needs the `sspc` Python module (bindings/ of this repository). It is found on
sys.path (PYTHONPATH, or installed into Blender's Python) or in the folder named in the
add-on's preferences ("sspc Module Folder"), which is then put on sys.path.

The package may live under any folder name except `sspc` (that is the module's name).
"""

bl_info = {
    "name": "Self-Supervised Post-Correction (sspc)",
    "author": "sspc developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Render > Sampling > Render > Denoise > Self-Supervised "
                "Post-Correction; Render menu",
    "description": "Removes the denoiser's bias from Cycles renders by self-supervised "
                   "post-correction (Back et al., SIGGRAPH 2022)",
    "category": "Render",
    "support": "COMMUNITY",
}

from . import (backend, blender_version, compositor, correction_options,  # noqa: E402
               denoiser_route, errors, farm, jobs, operators, output_paths, properties,
               result_image, run_summary, runner, scene_settings, seed_render, ui)

if "_loaded" in globals():  # script reload: pick up edited submodules
    import importlib

    # Each after the modules it imports from.
    for _m in (errors, backend, blender_version, scene_settings, compositor, denoiser_route,
               output_paths, seed_render, result_image, properties, correction_options,
               run_summary, jobs, runner, farm, ui, operators):
        importlib.reload(_m)
_loaded = True


_modules = (properties, operators, ui)


def register():
    too_old = blender_version.extension_too_old()
    if too_old:  # the wheel it bundles was never installed: nothing would work
        raise RuntimeError(too_old)
    for m in _modules:
        m.register()
    # Make a module folder named in the preferences importable right away.
    backend.apply_preferences()


def unregister():
    jobs.cancel_all()
    for m in reversed(_modules):
        m.unregister()
