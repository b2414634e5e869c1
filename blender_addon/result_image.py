# SPDX-License-Identifier: GPL-3.0-or-later
"""Showing the corrected EXR in Blender after a run: the Image datablock 'SSPC Result'
(reloaded in place when it exists, so that one datablock shows the latest result) and,
when asked, an Image node of that name in the compositor with a Viewer on its SSPC output.
The Composite output is never rewired: the user's compositing stays as it was. Main thread
only.
"""

import bpy

from .denoiser_route import compositor_tree

RESULT_IMAGE = "SSPC Result"
RESULT_NODE = "SSPC Result"
VIEWER_NODE = "SSPC Viewer"


def load_result(scene, settings, output, view_layer_name):
    """Loads `output` as the Image datablock 'SSPC Result' (and wires the compositor node)."""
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
        wire_compositor(scene, image, view_layer_name)
    return image


def wire_compositor(scene, image, view_layer_name):
    """An Image node 'SSPC Result' showing the corrected EXR; when the add-on creates it, a
    Viewer node on its SSPC output. The Composite output is left alone."""
    tree = compositor_tree(scene)
    if tree is None:
        return None
    node = tree.nodes.get(RESULT_NODE)
    created = node is None
    if created:
        node = tree.nodes.new("CompositorNodeImage")
        node.name = node.label = RESULT_NODE
        comp = next((n for n in tree.nodes if n.bl_idname == "CompositorNodeComposite"), None)
        if comp is not None:
            node.location = (comp.location.x - 300, comp.location.y - 300)
    node.image = image
    try:
        node.layer = view_layer_name
    except (TypeError, ValueError):
        pass
    socket = node.outputs.get("SSPC")
    if created and socket is not None:
        viewer = tree.nodes.new("CompositorNodeViewer")
        viewer.name = viewer.label = VIEWER_NODE
        viewer.location = (node.location.x + 300, node.location.y)
        tree.links.new(socket, viewer.inputs[0])
    return node
