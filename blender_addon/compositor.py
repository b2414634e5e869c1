# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's access to the compositor: the scene's compositing tree, its final output, and
feeding the corrected image into that output ("Send to Composite").

Wired, an Image node 'SSPC Result' (the corrected EXR, its SSPC pass) feeds the final output
in place of what fed it; that previous source, and the scene settings the wiring had to turn
on (Use Nodes, Compositing), are remembered on the node, so that unwire_result() puts the
compositing back as it was. Two readers must not see the wiring, because they want the
compositing the user made, not the last corrected image: the denoiser route (which filter
does the compositor apply? read-only, the panel asks while drawing) through
user_compositing_view(), and the seed renders (their Composite pass is the denoised image
that gets corrected) through the with-block user_compositing().

Blender 5.0 replaced scene.node_tree with scene.compositing_node_group and the Composite
node with the group's output; compositor_tree(), final_input() and _new_output() are the
places that know. Main thread only.
"""

import contextlib

import bpy

from .blender_version import GROUPS

RESULT_NODE = "SSPC Result"
LEGACY_VIEWER = "SSPC Viewer"  # made by versions that wired a Viewer instead of Composite
# Custom properties of the result node: what fed the final output before (node name, output
# identifier) and the scene settings the wiring turned on, to turn off again (comma-separated).
_PREVIOUS_NODE, _PREVIOUS_SOCKET = "sspc_previous_node", "sspc_previous_socket"
_TURNED_ON = "sspc_turned_on"
_GAP = 60  # node editor units between the result node and its neighbours


def compositor_tree(scene, in_use=True):
    """The scene's compositing node tree; with in_use, None when the compositor is off."""
    if GROUPS:  # no group: no compositing nodes
        return scene.compositing_node_group
    if in_use and not scene.use_nodes:
        return None
    return scene.node_tree


def final_input(tree):
    """The input socket whose image the compositor outputs: the active Composite node's
    Image input (5.0: the active Group Output's first input; an unmuted one, the active
    first, then a linked one), or None."""
    kind = "NodeGroupOutput" if GROUPS else "CompositorNodeComposite"
    composites = [n for n in tree.nodes if n.bl_idname == kind and not n.mute and n.inputs
                  and n.inputs[0].bl_idname != "NodeSocketVirtual"]
    composites.sort(key=lambda n: (not getattr(n, "is_active_output", False),
                                   not n.inputs[0].is_linked))
    return composites[0].inputs[0] if composites else None


def _source(socket):
    """The output socket linked into input `socket` (muted links count as none)."""
    for link in socket.links:
        if link.is_valid and not getattr(link, "is_muted", False):
            return link.from_socket
    return None


def _wiring(scene):
    """(tree, result node, final input) when the result node feeds the final output."""
    tree = compositor_tree(scene, in_use=False)
    node = tree.nodes.get(RESULT_NODE) if tree is not None else None
    target = final_input(tree) if node is not None else None
    source = _source(target) if target is not None else None
    if source is None or source.node != node:
        return None
    return tree, node, target


def _previous(tree, node):
    """The output socket that fed the final output before `node` was wired, or None."""
    name = node.get(_PREVIOUS_NODE, "")
    previous = tree.nodes.get(name) if name else None
    if previous is None:
        return None
    identifier = node.get(_PREVIOUS_SOCKET, "")
    return next((s for s in previous.outputs if s.identifier == identifier), None)


def _turned_on(node):
    return [name for name in node.get(_TURNED_ON, "").split(",") if name]


def _set_scene_flags(scene, names, value):
    for name in names:
        if name == "use_nodes":
            scene.use_nodes = value
        elif name == "use_compositing":
            scene.render.use_compositing = value


def user_compositing_view(scene):
    """(compositing on, tree or None, output socket feeding the final image or None) of the
    compositing as the user made it: the wiring of the result looked through. Reads only."""
    wiring = _wiring(scene)
    turned_on = _turned_on(wiring[1]) if wiring else []
    use_compositing = scene.render.use_compositing and "use_compositing" not in turned_on
    tree = None if "use_nodes" in turned_on else compositor_tree(scene)
    if tree is None:
        return use_compositing, None, None
    if wiring:
        return use_compositing, tree, _previous(tree, wiring[1])
    target = final_input(tree)
    return use_compositing, tree, _source(target) if target is not None else None


@contextlib.contextmanager
def user_compositing(scene):
    """The compositing as the user made it for the length of the with-block: the previous
    source feeds the final output again and the settings the wiring turned on are off (the
    seed renders must composite the denoiser's output, not the last corrected image)."""
    wiring = _wiring(scene)
    if wiring is None:
        yield
        return
    tree, node, target = wiring
    result_socket, previous = target.links[0].from_socket, _previous(tree, node)
    turned_on = _turned_on(node)
    _connect(tree, previous, target)
    _set_scene_flags(scene, turned_on, False)
    try:
        yield
    finally:
        _set_scene_flags(scene, turned_on, True)
        tree.links.new(result_socket, target)


def _connect(tree, socket, target):
    """Links output `socket` into input `target` alone (None: leaves `target` unlinked)."""
    for link in list(target.links):
        tree.links.remove(link)
    if socket is not None:
        tree.links.new(socket, target)


def wire_result(scene, image, view_layer_name):
    """Feeds the SSPC pass of `image` (layer `view_layer_name`) into the final output through
    the Image node 'SSPC Result', turning the compositor on when it is off. Running it again
    updates the node; nothing is added twice. Returns the node, or None when the image has no
    SSPC pass."""
    turned_on = []
    if compositor_tree(scene) is None:
        if GROUPS:  # a group as Blender's New makes it: Render Layers -> Group Output
            _new_group(scene)
        else:
            scene.use_nodes = True  # Blender adds Render Layers -> Composite to an empty tree
            turned_on.append("use_nodes")
    tree = compositor_tree(scene)
    target = final_input(tree)
    if target is None:
        target = _new_output(tree)
    wiring = _wiring(scene)
    node = tree.nodes.get(RESULT_NODE)
    created = node is None
    if created:
        node = _add_node(tree, "CompositorNodeImage", RESULT_NODE)
        _place_below(tree, node, target.node)
    node.image = image
    try:
        node.layer = view_layer_name
    except (TypeError, ValueError):
        pass  # an EXR of one layer has no choice
    socket = node.outputs.get("SSPC")
    if socket is None:  # not a corrected EXR: leave the compositing as it was
        if created:
            tree.nodes.remove(node)
        _set_scene_flags(scene, turned_on, False)
        return None
    legacy = tree.nodes.get(LEGACY_VIEWER)
    if legacy is not None:
        tree.nodes.remove(legacy)  # the Composite output shows the result now
    if not scene.render.use_compositing:
        scene.render.use_compositing = True  # the final image is the compositor's
        turned_on.append("use_compositing")
    if wiring is None:  # remember what fed the output (nothing of ours)
        previous = _source(target)
        node[_PREVIOUS_NODE] = previous.node.name if previous is not None else ""
        node[_PREVIOUS_SOCKET] = previous.identifier if previous is not None else ""
        node[_TURNED_ON] = ",".join(turned_on)
    else:
        node[_TURNED_ON] = ",".join(sorted(set(_turned_on(node)) | set(turned_on)))
    _connect(tree, socket, target)
    return node


def unwire_result(scene):
    """Puts the compositing back as it was before wire_result(): the previous source feeds
    the final output and the settings the wiring turned on are off again, unless the user has
    since fed the output from elsewhere. Removes the node 'SSPC Result'; True when there was
    one."""
    tree = compositor_tree(scene, in_use=False)
    node = tree.nodes.get(RESULT_NODE) if tree is not None else None
    if node is None:
        return False
    wiring = _wiring(scene)
    if wiring is not None:
        _connect(tree, _previous(tree, node), wiring[2])
        _set_scene_flags(scene, _turned_on(node), False)
    tree.nodes.remove(node)
    return True


def _new_output(tree):
    """A final output for `tree`; returns its image input."""
    if not GROUPS:
        return _add_node(tree, "CompositorNodeComposite", "Composite").inputs[0]
    if not any(i.in_out == "OUTPUT" for i in tree.interface.items_tree
               if i.item_type == "SOCKET"):
        tree.interface.new_socket("Image", in_out="OUTPUT", socket_type="NodeSocketColor")
    return _add_node(tree, "NodeGroupOutput", "Group Output").inputs[0]


def _new_group(scene):
    """Blender 5.0: the scene's compositing node group, Render Layers into its output (it
    passes the render through, as no compositing does: it is left when unwired)."""
    tree = bpy.data.node_groups.new("Compositor Nodes", "CompositorNodeTree")
    scene.compositing_node_group = tree
    layers = _add_node(tree, "CompositorNodeRLayers", "Render Layers")
    output = _new_output(tree)
    layers.location, output.node.location = (-300, 0), (200, 0)
    tree.links.new(layers.outputs["Image"], output)
    return tree


def _add_node(tree, bl_idname, name):
    node = tree.nodes.new(bl_idname)
    node.name = node.label = name
    return node


def _absolute(node):
    """A node's location in the tree (nodes in a frame store theirs relative to it)."""
    x, y = node.location
    parent = node.parent
    while parent is not None:
        x, y = x + parent.location.x, y + parent.location.y
        parent = parent.parent
    return x, y


def _height(node):
    """A node's drawn height; estimated in background mode, where nothing is drawn."""
    if node.dimensions.y > 0:
        return node.dimensions.y / max(bpy.context.preferences.system.ui_scale, 1e-3)
    sockets = sum(1 for s in list(node.inputs) + list(node.outputs) if s.enabled and
                  not s.hide)
    previews = {"CompositorNodeImage", "CompositorNodeRLayers"}  # an image, a datablock row
    return 60 + 24 * sockets + (260 if node.bl_idname in previews else 40)


def _place_below(tree, node, output_node):
    """Under every other node, its right edge left of the output node's left edge: it
    covers nothing and its link runs up into the output."""
    others = [n for n in tree.nodes if n != node and n.bl_idname != "NodeFrame"]
    bottom = min((_absolute(n)[1] - _height(n) for n in others), default=0.0)
    x = _absolute(output_node)[0] - _GAP - node.width
    node.location = (x, bottom - _GAP)
