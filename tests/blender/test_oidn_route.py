# SPDX-License-Identifier: GPL-3.0-or-later
"""The artist's path in an official Blender (4.5 LTS as the bpy module; Cycles with
OpenImageDenoise): two seeds rendered with Cycles' own OIDN denoising (albedo + normal, as
Blender sets it up), the passes read as that version writes them (Combined = denoised,
Noisy Image, Denoising Albedo/Normal/Depth), two view layers of the artist's naming, each
corrected into its own SSPC pass, and the result fed into that version's compositor.

Needs a Cycles with OpenImageDenoise: ctest registers it for the bpy target only."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

if not common.CYCLES_HAS_OIDN:
    raise SystemExit("test_oidn_route needs Cycles with OpenImageDenoise; this Blender %s has "
                     "none" % bpy.app.version_string)

WORK = common.test_dir("oidn_route")
addon = common.install_addon(WORK)
scene = common.make_scene(size=48, samples=8, compositor=None)
LAYERS = ("Hero", "Back Plate")  # the artist's names, one with a space
scene.view_layers[0].name = LAYERS[0]
scene.view_layers.new(LAYERS[1])
OUT_DIR = os.path.join(WORK, "frame")


def test_the_route_is_cycles_oidn_with_albedo_and_normal():
    assert scene.cycles.use_denoising and scene.cycles.denoiser == "OPENIMAGEDENOISE"
    assert scene.cycles.denoising_input_passes == "RGB_ALBEDO_NORMAL"
    route = addon.denoiser_route.choose_route(scene, scene.view_layers[0])
    assert route.kind == "CYCLES" and "OPENIMAGEDENOISE" in route.text, route.text


def test_every_view_layer_is_corrected_from_the_passes_as_written():
    # paper: no safety net, which on a frame this small gives OIDN's image back whole, and
    # this test is about the passes reaching the correction (test_correct_files: the net).
    common.configure(scene, preset="PAPER", keep_seeds=True, add_compositor_node=True,
                     output_path=os.path.join(OUT_DIR, "shot_"))
    before = common.scene_state(scene)
    assert bpy.ops.sspc.render_frame() == {"FINISHED"}
    common.assert_state(scene, before)
    summary = addon.run_summary.last_summary
    assert "OPENIMAGEDENOISE" in summary.route, summary.route
    output = os.path.join(OUT_DIR, "shot_0001.exr")
    out = common.read_exr(output)
    seed_a = common.read_exr(os.path.join(OUT_DIR, "shot_0001.seed_A.exr"))
    seed_b = common.read_exr(os.path.join(OUT_DIR, "shot_0001.seed_B.exr"))
    for layer in LAYERS:
        for pass_name in ("Combined.R", "Noisy Image.R", "Denoising Albedo.R",
                          "Denoising Normal.X", "Denoising Depth.Z"):
            assert "%s.%s" % (layer, pass_name) in seed_a, (layer, pass_name, sorted(seed_a))
        noisy = rgb(seed_a, layer + ".Noisy Image."), rgb(seed_b, layer + ".Noisy Image.")
        denoised = rgb(seed_a, layer + ".Combined."), rgb(seed_b, layer + ".Combined.")
        assert not np.array_equal(*noisy), "the seeds rendered the same noise"
        assert not np.allclose(noisy[0], denoised[0], atol=1e-3), "Combined is not denoised"
        corrected = rgb(out, layer + ".SSPC.")
        assert corrected.shape == (48, 48, 3) and np.isfinite(corrected).all()
        assert corrected.min() >= 0 and corrected.max() > 0
        assert not np.array_equal(corrected, 0.5 * (denoised[0] + denoised[1]))
        for name, pixels in seed_a.items():  # every pass of seed A kept as it was
            assert np.array_equal(out[name], pixels), name
    assert common.leftovers(OUT_DIR) == []


def test_the_result_feeds_this_versions_composite_output():
    tree = addon.compositor.compositor_tree(scene)
    node = tree.nodes.get("SSPC Result")
    assert node is not None and node.layer == LAYERS[0], node and node.layer
    target = addon.compositor.final_input(tree)
    link = target.links[0]
    assert (link.from_node, link.from_socket.name) == (node, "SSPC")
    # The scene had no compositing: the wiring turned it on, and unticking turns it off again
    # (5.0: the node group it made stays, passing the render through as no group does).
    assert common.compositing_on(scene)
    common.configure(scene, add_compositor_node=False)
    assert "SSPC Result" not in tree.nodes
    assert all(ln.from_node.name != "SSPC Result" for ln in target.links)
    if common.GROUPS:
        assert [ln.from_node.bl_idname for ln in target.links] == ["CompositorNodeRLayers"]
    else:
        assert not common.compositing_on(scene)


def rgb(channels, prefix):
    return np.stack([channels[prefix + c] for c in "RGB"], axis=-1)


checks = common.Checks()
checks.run(test_the_route_is_cycles_oidn_with_albedo_and_normal)
checks.run(test_every_view_layer_is_corrected_from_the_passes_as_written)
checks.run(test_the_result_feeds_this_versions_composite_output)
checks.finish()
