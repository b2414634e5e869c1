# SPDX-License-Identifier: GPL-3.0-or-later
"""sspc.render_frame on a tiny procedural scene with a compositor Bilateral Blur as the
denoiser: the EXR holds every pass of the seed render plus SSPC, the scene settings are
restored (also after an error), and a scene without a denoiser is refused clearly."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

WORK = common.test_dir("render_frame")
addon = common.install_addon(WORK)
scene = common.make_scene()


def test_writes_seed_passes_plus_sspc():
    out_dir = os.path.join(WORK, "frame")
    common.configure(scene, keep_seeds=True, visibility_pass="AO", add_compositor_node=True,
                     output_path=os.path.join(out_dir, "shot_"))
    before = common.scene_state(scene)
    assert scene.view_layers[0].cycles.denoising_store_passes is False
    result = bpy.ops.sspc.render_frame()
    assert result == {"FINISHED"}, result
    common.assert_state(scene, before)

    output = os.path.join(out_dir, "shot_0001.exr")
    seed_a = os.path.join(out_dir, "shot_0001.seed_A.exr")
    seed_b = os.path.join(out_dir, "shot_0001.seed_B.exr")
    assert sorted(os.listdir(out_dir)) == sorted(map(os.path.basename,
                                                     (output, seed_a, seed_b))), \
        os.listdir(out_dir)
    out, a, b = (common.read_exr(p) for p in (output, seed_a, seed_b))
    for name in ("ViewLayer.Combined.R", "ViewLayer.Denoising Albedo.R",
                 "ViewLayer.Denoising Normal.X", "ViewLayer.%s.R" % common.AO_PASS,
                 "Composite.Combined.R"):
        assert name in a, "seed render lacks %s: %s" % (name, sorted(a))
    added = set(out) - set(a)
    assert set(a) <= set(out), sorted(set(a) - set(out))
    assert {"ViewLayer.SSPC." + c for c in "RGB"} <= added <= \
        {"ViewLayer.SSPC." + c for c in "RGBA"}, sorted(added)
    for name, pixels in a.items():
        assert np.array_equal(out[name], pixels), "pass %s differs from seed A's" % name
    assert not np.array_equal(a["ViewLayer.Combined.R"], b["ViewLayer.Combined.R"]), \
        "the two seeds rendered the same noise"
    corrected = np.stack([out["ViewLayer.SSPC." + c] for c in "RGB"], axis=-1)
    assert corrected.shape == (64, 64, 3)
    assert np.isfinite(corrected).all() and corrected.min() >= 0 and corrected.max() > 0

    # Rendered at half the samples each, seeds 7 and 8.
    summary = addon.run_summary.last_summary
    assert summary.written == [(1, output)] and not summary.cancelled
    assert "compositor" in summary.route and "Bilateral" in summary.route, summary.route

    # Loaded as an image datablock and fed into the Composite output (test_compositor.py
    # checks that in detail).
    image = bpy.data.images.get("SSPC Result")
    assert image is not None and os.path.samefile(bpy.path.abspath(image.filepath), output)
    node = common.compositor_tree(scene).nodes.get("SSPC Result")
    assert node is not None and node.image == image
    comp = next(n for n in common.compositor_tree(scene).nodes if n.bl_idname == common.COMPOSITE)
    link = comp.inputs["Image"].links[0]
    assert (link.from_node, link.from_socket.name) == (node, "SSPC")
    assert common.leftovers(out_dir) == []
    # Unticking leaves the compositor as the other tests expect it.
    common.configure(scene, keep_seeds=False, visibility_pass="NONE",
                     add_compositor_node=False)
    assert "SSPC Result" not in common.compositor_tree(scene).nodes
    assert comp.inputs["Image"].links[0].from_node.name == "Bilateral Blur"


def test_a_killed_runs_seed_folder_is_removed_by_the_next_run():
    import socket
    import subprocess
    out_dir = os.path.join(WORK, "debris")
    os.makedirs(out_dir)
    host = socket.gethostname()
    gone = subprocess.Popen(["true"])
    gone.wait()  # reaped: a pid no process has
    dead = os.path.join(out_dir, ".sspc-1-%s-%d-x1y2" % (host, gone.pid))
    live = os.path.join(out_dir, ".sspc-1-%s-%d-x1y2" % (host, os.getpid()))
    other_host = os.path.join(out_dir, ".sspc-1-render-node-7-%d-x1y2" % gone.pid)
    for folder in (dead, live, other_host):
        os.makedirs(folder)
        open(os.path.join(folder, "seed_A.exr"), "w").close()
    common.configure(scene, output_path=os.path.join(out_dir, "shot_"))
    assert bpy.ops.sspc.render_frame() == {"FINISHED"}
    assert not os.path.exists(dead)
    assert os.path.isdir(live) and os.path.isdir(other_host)
    assert os.path.isfile(os.path.join(out_dir, "shot_0001.exr"))


def test_default_output_is_render_path_numbered():
    scene.render.filepath = os.path.join(WORK, "default", "render_###")
    common.configure(scene, output_path="", load_image=False, keep_seeds=False)
    scene.frame_set(2)
    before = common.scene_state(scene)
    assert bpy.ops.sspc.render_frame() == {"FINISHED"}
    common.assert_state(scene, before)
    files = os.listdir(os.path.join(WORK, "default"))
    assert files == ["render_002.exr"], files
    scene.frame_set(1)


def test_output_path_numbering_matches_blender():
    """The add-on numbers outputs itself (the panel may not touch the scene while drawing);
    compare with Blender's own frame_path for a multilayer EXR output."""
    r = scene.render
    with addon.scene_settings.SceneSettings(scene) as s:
        s.set_format(r.image_settings, "OPEN_EXR_MULTILAYER")
        s.set(r, "use_file_extension", True)
        s.set(r, "filepath", r.filepath)  # restored with the rest
        for pattern in ("/tmp/x/", "/tmp/x/shot_", "/tmp/x/shot_###_v2", "/tmp/x/a#b##.exr",
                        "/tmp/x/name.exr", "/tmp/x/name.png", "/tmp/x/ab##cd#"):
            for frame in (1, 12, 12345):
                r.filepath = pattern
                ours = addon.output_paths.frame_path(pattern, frame)
                theirs = r.frame_path(frame=frame)
                assert ours == theirs, (pattern, frame, ours, theirs)


def test_settings_restored_after_error():
    calls = []
    real = addon.seed_render.render_still

    def failing_render(sc):
        calls.append(sc.cycles.seed)
        if len(calls) == 2:
            raise RuntimeError("simulated render failure")
        return real(sc)

    out_dir = os.path.join(WORK, "error")
    common.configure(scene, output_path=os.path.join(out_dir, "x_"))
    before = common.scene_state(scene)
    common.expect_render_failure(addon, failing_render)
    assert calls == [7, 8], calls
    common.assert_state(scene, before, " after an error")
    assert os.listdir(out_dir) == [], os.listdir(out_dir)


def expect_no_denoiser():
    before = common.scene_state(scene)
    try:
        bpy.ops.sspc.render_frame()
    except RuntimeError as e:
        message = str(e)
    else:
        raise AssertionError("rendered without a denoiser")
    assert "No denoiser" in message and "OpenImageDenoise" in message, message
    common.assert_state(scene, before)
    return message


def test_no_denoiser_is_refused():
    tree = common.compositor_tree(scene)
    bil = next(n for n in tree.nodes if n.bl_idname == "CompositorNodeBilateralblur")
    try:
        bil.mute = True  # the compositor passes the render through
        print("message:", expect_no_denoiser())
        bil.mute = False
        scene.render.use_compositing = False
        expect_no_denoiser()
        scene.render.use_compositing = True
        with common.without_compositor_nodes(scene):
            expect_no_denoiser()
    finally:
        bil.mute = False
        scene.render.use_compositing = True
    # A Denoise node does nothing without OpenImageDenoise: refused too.
    if "OPENIMAGEDENOISE" not in addon.denoiser_route.cycles_denoisers():
        common.build_compositor(scene, "PASSTHROUGH")
        tree = common.compositor_tree(scene)
        rl = next(n for n in tree.nodes if n.bl_idname == "CompositorNodeRLayers")
        comp = next(n for n in tree.nodes if n.bl_idname == common.COMPOSITE)
        den = tree.nodes.new("CompositorNodeDenoise")
        tree.links.new(rl.outputs["Image"], den.inputs["Image"])
        tree.links.new(den.outputs["Image"], comp.inputs["Image"])
        try:
            expect_no_denoiser()
        finally:
            common.build_compositor(scene, "BILATERAL")


def test_needs_cycles():
    scene.render.engine = common.OTHER_ENGINE
    try:
        bpy.ops.sspc.render_frame()
    except RuntimeError as e:
        assert "Cycles" in str(e), e
    else:
        raise AssertionError("rendered with EEVEE")
    finally:
        scene.render.engine = "CYCLES"


checks = common.Checks()
checks.run(test_writes_seed_passes_plus_sspc)
checks.run(test_a_killed_runs_seed_folder_is_removed_by_the_next_run)
checks.run(test_default_output_is_render_path_numbered)
checks.run(test_output_path_numbering_matches_blender)
checks.run(test_settings_restored_after_error)
checks.run(test_no_denoiser_is_refused)
checks.run(test_needs_cycles)
common.disable_addon()
checks.finish()
