# SPDX-License-Identifier: GPL-3.0-or-later
"""Showing the corrected EXR in Blender after a run: the Image datablock 'SSPC Result'
(reloaded in place when it exists, so that one datablock shows the latest result) and, with
Send to Composite, its SSPC pass fed into the compositor's final output (compositor.py), so
that the render Blender shows and saves is the corrected one. Main thread only.
"""

import bpy

from . import compositor

RESULT_IMAGE = "SSPC Result"


def load_result(scene, settings, output, view_layer_name):
    """Loads `output` as the Image datablock 'SSPC Result' (and wires the compositor)."""
    if not (settings.load_image or settings.add_compositor_node):
        return None
    image = bpy.data.images.get(RESULT_IMAGE)
    if image is None:
        image = bpy.data.images.load(output, check_existing=False)
        image.name = RESULT_IMAGE
    else:
        image.filepath = output
        image.reload()
    if settings.add_compositor_node:
        compositor.wire_result(scene, image, view_layer_name)
    return image
