# SPDX-License-Identifier: GPL-3.0-or-later
"""Which denoiser the post-correction corrects, i.e. where the denoised image of each seed
render comes from: Cycles' own denoiser output when the scene denoises with a denoiser this
build has (Noisy Image + Combined), else the Composite output when the compositor filters the
render; a scene with neither is refused with a message that says what to turn on. The panel
asks on every redraw, so the lookups here read the scene and change nothing.
"""

import bpy

from . import compositor
from .blender_version import OUTPUT_NODE, USE_NODES
from .errors import SSPCError


_denoisers = None


def cycles_denoisers():
    """The Cycles denoisers this Blender build can run ('OPENIMAGEDENOISE', 'OPTIX');
    looked up once per session (the panel asks on every redraw)."""
    global _denoisers
    if _denoisers is None:
        _denoisers = _find_cycles_denoisers()
    return list(_denoisers)


def _find_cycles_denoisers():
    names = []
    try:
        import _cycles
        if getattr(_cycles, "with_openimagedenoise", False):
            names.append("OPENIMAGEDENOISE")
    except ImportError:
        pass
    try:
        prefs = bpy.context.preferences.addons["cycles"].preferences
        if prefs.get_devices_for_type("OPTIX"):
            names.append("OPTIX")
    except Exception:  # no Cycles preferences, no CUDA runtime, ...
        pass
    return names


_PASSTHROUGH = {"NodeReroute", "CompositorNodeRLayers"}


def compositor_filter(scene):
    """Names of the compositor nodes that change what reaches the final output, in the
    compositing the user made (the add-on's Send to Composite wiring looked through).

    Empty when the compositor is off, has no linked Composite node, or only passes the
    render through (reroutes, muted nodes, and Denoise nodes when the build has no
    OpenImageDenoise: they copy their input).
    """
    use_compositing, tree, source = compositor.user_compositing_view(scene)
    if not use_compositing or source is None:
        return []
    oidn = "OPENIMAGEDENOISE" in cycles_denoisers()
    effective, seen = [], set()

    def visit(node):
        if node.name in seen:
            return
        seen.add(node.name)
        passthrough = (node.mute or node.bl_idname in _PASSTHROUGH
                       or (node.bl_idname == "CompositorNodeDenoise" and not oidn))
        if not passthrough:
            effective.append(node.name)
        for socket in node.inputs:
            for link in socket.links:
                if not getattr(link, "is_muted", False) and link.is_valid:
                    visit(link.from_node)

    visit(source.node)
    return effective


class Route:
    """Where the denoised image comes from."""

    def __init__(self, kind, text, disable_cycles_denoising=False):
        self.kind = kind  # "CYCLES" or "COMPOSITOR"
        self.text = text
        self.disable_cycles_denoising = disable_cycles_denoising


def choose_route(scene, view_layer):
    if scene.render.engine != "CYCLES":
        raise SSPCError("Post-correction needs Cycles (two seeds with Denoising Data); the "
                        "render engine is %s" % scene.render.engine)
    cycles = scene.cycles
    wants = bool(cycles.use_denoising and view_layer.cycles.use_denoising)
    available = cycles_denoisers()
    if wants and available and cycles.denoiser in available:
        return Route("CYCLES", "Cycles denoiser (%s): Noisy Image + Combined"
                     % cycles.denoiser)
    nodes = compositor_filter(scene)
    if nodes:
        text = "compositor (%s): Composite.Combined" % ", ".join(nodes[:3])
        if wants:
            text += "; Cycles denoising is off for the seed renders (%s)" % (
                "this build has no Cycles denoiser" if not available
                else "denoiser %s unavailable" % cycles.denoiser)
        return Route("COMPOSITOR", text, disable_cycles_denoising=wants)
    use_compositing, tree, _ = compositor.user_compositing_view(scene)
    if wants:
        why = ("this Blender build has no Cycles denoiser (no OpenImageDenoise, no OptiX)"
               if not available else "the denoiser %s is not available" % cycles.denoiser)
    else:
        why = "Cycles denoising is off for this scene/view layer"
    raise SSPCError(
        "No denoiser: %s, and the compositor does not filter the render (%s). Turn on "
        "Render > Sampling > Denoise with a build that has OpenImageDenoise, or put a "
        "filter (a Denoise node needs OpenImageDenoise too; e.g. Bilateral Blur) between "
        "Render Layers and %s with %s and Post Processing > Compositing on."
        % (why, "compositing is off" if not use_compositing
           else "no compositor nodes" if tree is None
           else "%s only receives the render" % OUTPUT_NODE, OUTPUT_NODE, USE_NODES))


def corrected_view_layers(scene, view_layer, route):
    """The view layers a frame run corrects. With Cycles' denoiser, every view layer Blender
    renders, when each has its own denoised Combined and Noisy Image (Cycles denoising on for
    it); otherwise `view_layer` alone: through the compositor, Composite is one image for all
    of them."""
    if route.kind != "CYCLES" or scene.render.use_single_layer:
        return [view_layer]
    rendered = [vl for vl in scene.view_layers if vl.use]
    if view_layer not in rendered or not all(vl.cycles.use_denoising for vl in rendered):
        return [view_layer]
    return rendered
