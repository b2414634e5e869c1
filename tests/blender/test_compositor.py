# SPDX-License-Identifier: GPL-3.0-or-later
"""Send to Composite (scene.sspc.add_compositor_node): after sspc.render_frame the corrected
pass feeds the Composite output, so that the render Blender composites and saves is the
corrected one; the seed renders still see the user's compositing; running again adds nothing;
unticking puts the previous input back; a scene without compositing gets it turned on and
off again."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

WORK = common.test_dir("compositor")
addon = common.install_addon(WORK)
scene = common.make_scene()
tree = common.compositor_tree(scene)
s = scene.sspc


def composite():
    return next(n for n in tree.nodes if n.bl_idname == common.COMPOSITE)


def feeder():
    """(node name, output name) linked into the Composite node's Image input, or None."""
    links = composite().inputs["Image"].links
    return (links[0].from_node.name, links[0].from_socket.name) if links else None


USERS = ("Bilateral Blur", "Image")  # what make_scene() feeds into Composite
WIRED = ("SSPC Result", "SSPC")


def correct(name, fed_during_seed_renders=None):
    """sspc.render_frame into WORK/<name>; returns the output EXR's channels. Records in
    `fed_during_seed_renders` what fed Composite while each seed rendered."""
    real = addon.seed_render.render_still

    def recording_render(sc):
        if fed_during_seed_renders is not None:
            fed_during_seed_renders.append(feeder())
        return real(sc)

    common.configure(scene, output_path=os.path.join(WORK, name, "shot_"),
                     add_compositor_node=True)
    addon.seed_render.render_still = recording_render
    try:
        assert bpy.ops.sspc.render_frame() == {"FINISHED"}
    finally:
        addon.seed_render.render_still = real
    return common.read_exr(os.path.join(WORK, name, "shot_0001.exr"))


def rgb(channels, prefix):
    return np.stack([channels[prefix + c] for c in "RGB"], axis=-1)


def render_composite(name):
    """What F12 composites, saved as a float EXR (as an artist saves the render): RGB.
    Without Cycles' denoiser, which this Blender build may lack (the compositor denoises)."""
    r, im, c = scene.render, scene.render.image_settings, scene.cycles
    saved = (r.filepath, r.use_file_extension, im.file_format, im.color_depth, im.color_mode,
             c.use_denoising)
    path = os.path.join(WORK, name + ".exr")
    try:
        r.filepath, r.use_file_extension = path, True
        im.file_format, im.color_depth, im.color_mode = "OPEN_EXR", "32", "RGB"
        c.use_denoising = False
        assert bpy.ops.render.render(write_still=True) == {"FINISHED"}
    finally:
        (r.filepath, r.use_file_extension, im.file_format, im.color_depth, im.color_mode,
         c.use_denoising) = saved
    channels = common.read_exr(path)
    return np.stack([channels[c] for c in "RGB"], axis=-1)


def node_bottom(node):
    """A generous lower bound of a node's bottom edge (nothing is drawn in background mode,
    so dimensions are 0): a header plus a row per visible socket."""
    sockets = sum(1 for so in list(node.inputs) + list(node.outputs)
                  if so.enabled and not so.hide)
    return node.location.y - 30 - 20 * sockets


state = {}


def test_the_corrected_pass_feeds_composite():
    assert feeder() == USERS
    before = {n.name for n in tree.nodes}
    out = correct("first")
    state["first"] = out
    assert feeder() == WIRED, feeder()
    node = tree.nodes["SSPC Result"]
    assert node.bl_idname == "CompositorNodeImage" and node.image.name == "SSPC Result"
    assert os.path.samefile(bpy.path.abspath(node.image.filepath),
                            os.path.join(WORK, "first", "shot_0001.exr"))
    assert node.layer == "ViewLayer", node.layer
    assert {n.name for n in tree.nodes} == before | {"SSPC Result"}, \
        sorted(n.name for n in tree.nodes)
    # Placed in free space: under every other node, left of Composite.
    others = [n for n in tree.nodes if n != node]
    assert node.location.y < min(node_bottom(n) for n in others), \
        [(n.name, tuple(n.location)) for n in tree.nodes]
    assert node.location.x + node.width < composite().location.x


def test_the_rendered_composite_is_the_corrected_pass():
    corrected = rgb(state["first"], "ViewLayer.SSPC.")
    composited = render_composite("f12")
    assert composited.shape == corrected.shape, (composited.shape, corrected.shape)
    assert np.allclose(composited, corrected, rtol=1e-6, atol=1e-6), \
        np.abs(composited - corrected).max()
    denoised = rgb(state["first"], "Composite.Combined.")  # what Composite showed before
    assert not np.allclose(denoised, corrected, atol=1e-4)


def test_running_again_adds_nothing_and_the_seeds_see_the_users_compositing():
    nodes = sorted(n.name for n in tree.nodes)
    assert addon.denoiser_route.compositor_filter(scene) == ["Bilateral Blur"]
    route = addon.denoiser_route.choose_route(scene, scene.view_layers[0])
    assert route.kind == "COMPOSITOR" and "Bilateral Blur" in route.text, route.text
    fed = []
    second = correct("second", fed)
    assert fed == [USERS, USERS], fed
    assert feeder() == WIRED and sorted(n.name for n in tree.nodes) == nodes
    # The seed renders composited the Bilateral Blur (same seeds: the same pixels), not the
    # first run's corrected image.
    first = state["first"]
    assert np.array_equal(rgb(second, "Composite.Combined."), rgb(first, "Composite.Combined."))
    assert os.path.samefile(bpy.path.abspath(tree.nodes["SSPC Result"].image.filepath),
                            os.path.join(WORK, "second", "shot_0001.exr"))


def test_a_failed_seed_render_leaves_the_wiring():
    def failing_render(sc):
        raise RuntimeError("simulated render failure")

    common.configure(scene, output_path=os.path.join(WORK, "error", "x_"))
    common.expect_render_failure(addon, failing_render)
    assert feeder() == WIRED, feeder()


def test_unticking_puts_the_previous_input_back():
    s.add_compositor_node = False
    assert feeder() == USERS, feeder()
    assert "SSPC Result" not in tree.nodes
    assert bpy.data.images.get("SSPC Result") is not None  # the result stays loaded
    s.add_compositor_node = True  # ticking wires the loaded result again
    assert feeder() == WIRED, feeder()
    s.add_compositor_node = False
    assert feeder() == USERS, feeder()


def test_unticking_leaves_a_link_the_user_made_since():
    s.add_compositor_node = True
    rl = next(n for n in tree.nodes if n.bl_idname == "CompositorNodeRLayers")
    tree.links.new(rl.outputs["Image"], composite().inputs["Image"])
    s.add_compositor_node = False
    assert feeder() == ("Render Layers", "Image"), feeder()
    assert "SSPC Result" not in tree.nodes
    tree.links.new(tree.nodes["Bilateral Blur"].outputs["Image"], composite().inputs["Image"])


def test_compositing_is_turned_on_and_off_again():
    common.set_compositing(scene, False)
    try:
        s.add_compositor_node = True
        assert common.compositing_on(scene)
        assert feeder() == WIRED, feeder()
        # For the denoiser route and the seed renders, compositing is still off.
        assert addon.denoiser_route.compositor_filter(scene) == []
        try:
            addon.denoiser_route.choose_route(scene, scene.view_layers[0])
        except addon.errors.SSPCError as e:
            assert "compositing is off" in str(e), e
        else:
            raise AssertionError("a route through the compositor the user turned off")
        with addon.compositor.user_compositing(scene):
            assert not scene.render.use_compositing and not common.compositing_on(scene)
            assert feeder() == USERS, feeder()
        assert common.compositing_on(scene) and feeder() == WIRED
        s.add_compositor_node = False
        assert not scene.render.use_compositing and not common.compositing_on(scene)
        assert feeder() == USERS, feeder()
    finally:
        common.set_compositing(scene, True)


checks = common.Checks()
checks.run(test_the_corrected_pass_feeds_composite)
checks.run(test_the_rendered_composite_is_the_corrected_pass)
checks.run(test_running_again_adds_nothing_and_the_seeds_see_the_users_compositing)
checks.run(test_a_failed_seed_render_leaves_the_wiring)
checks.run(test_unticking_puts_the_previous_input_back)
checks.run(test_unticking_leaves_a_link_the_user_made_since)
checks.run(test_compositing_is_turned_on_and_off_again)
common.disable_addon()
checks.finish()
