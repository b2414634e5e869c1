# SPDX-License-Identifier: GPL-3.0-or-later
"""Rendering a frame's two seed halves: the same frame twice with seeds s and s+1 and half
the samples each, as 32-bit multilayer EXRs with Denoising Data passes, into the files of a
FramePlan, through the compositing the user made (not the corrected image that Send to
Composite feeds into the output). Every scene setting changed for it is restored before
render_seeds() returns or raises. Main thread only; tests replace render_still() on this
module to simulate failures.
"""

import os

import bpy

from . import compositor
from .output_paths import HALVES
from .errors import SSPCError
from .scene_settings import SceneSettings


def half_samples(scene):
    return max(1, scene.cycles.samples // 2)


def render_still(scene):
    """One render of the scene written to scene.render.filepath (replaceable in tests)."""
    return bpy.ops.render.render(write_still=True, scene=scene.name)


def render_seeds(scene, view_layers, settings, plan, log=None, halves=HALVES, vector=False):
    """Renders plan.frame once per half in `halves` (seed A: the scene's seed s, B: s + 1;
    half the samples each) into plan's seed files, with the passes the correction reads on
    for each of `view_layers`, and with `vector` the Vector pass the temporal history moves
    the frame before along (unless motion blur is on: Cycles then writes none). A farm's
    render task renders one half; a frame run both. Every changed setting is restored before
    this returns or raises."""
    render, cycles = scene.render, scene.cycles
    base_seed = cycles.seed
    with SceneSettings(scene) as s, compositor.user_compositing(scene):
        s.set_frame(plan.frame)
        s.set(cycles, "samples", half_samples(scene))
        s.set(render, "use_file_extension", True)
        im = render.image_settings
        s.set_format(im, "OPEN_EXR_MULTILAYER")
        s.set(im, "color_depth", "32")
        s.set(im, "exr_codec", "ZIP")
        s.set(im, "color_mode", "RGBA")
        for view_layer in view_layers:
            s.set(view_layer.cycles, "denoising_store_passes", True)
            if settings.visibility_pass == "AO":
                s.set(view_layer, "use_pass_ambient_occlusion", True)
            if vector and not render.use_motion_blur:
                s.set(view_layer, "use_pass_vector", True)
        if plan.route.disable_cycles_denoising:
            s.set(cycles, "use_denoising", False)
        for half in halves:
            path, seed = plan.seed_path(half), base_seed + HALVES.index(half)
            s.set(cycles, "seed", seed)
            s.set(render, "filepath", path)
            if log:
                log("frame %d: rendering seed %d (%d samples) ..."
                    % (plan.frame, seed, cycles.samples))
            result = render_still(scene)
            if "FINISHED" not in result:
                raise SSPCError("Render of frame %d cancelled" % plan.frame)
            if not os.path.isfile(path):
                raise SSPCError("Render of frame %d wrote no %s" % (plan.frame, path))
