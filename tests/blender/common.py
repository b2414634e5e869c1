# SPDX-License-Identifier: GPL-3.0-or-later
"""Helpers of the Blender add-on tests, run inside Blender (blender -b --factory-startup
--python-exit-code 1 --python tests/blender/test_*.py) or in Python with official Blender as
the bpy module (the project's .venv: .venv/bin/python tests/blender/test_*.py).

Environment (ctest sets all of it; the defaults suit a build in <repo>/build):
  SSPC_ADDON_DIR        the add-on sources (default <repo>/blender_addon)
  PYTHONPATH            must let Blender import sspc (e.g. <build>/python)
  SSPC_CLI              the sspc command (default <repo>/build/bin/sspc)
  SSPC_EXAMPLE_DIR      the example frame (default <repo>/examples/data)
  SSPC_TEST_DIR         scratch folder of this test (default: a new temporary folder)
  BLENDER_USER_SCRIPTS  where the add-on gets installed; ctest points it into the build tree
                        so that the tests never touch ~/.config/blender
"""

import contextlib
import importlib.util
import os
import shutil
import sys
import tempfile
import time
import traceback

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
ADDON_DIR = os.environ.get("SSPC_ADDON_DIR", os.path.join(REPO, "blender_addon"))
SSPC_CLI = os.environ.get("SSPC_CLI", os.path.join(REPO, "build", "bin", "sspc"))
EXAMPLE_DIR = os.environ.get("SSPC_EXAMPLE_DIR", os.path.join(REPO, "examples", "data"))
ADDON_NAME = "sspc_blender"
#: This build's Cycles has OpenImageDenoise (official builds; Debian's 3.4 has not).
CYCLES_HAS_OIDN = bool(getattr(__import__("_cycles"), "with_openimagedenoise", False))
#: bpy imported as a Python module (no Blender executable: the CLI tests cannot run there).
RUNNING_AS_MODULE = not bpy.app.binary_path
#: A render engine other than Cycles (EEVEE's identifier was BLENDER_EEVEE_NEXT in 4.2-4.5).
OTHER_ENGINE = next(e for e in ("BLENDER_EEVEE", "BLENDER_EEVEE_NEXT", "BLENDER_WORKBENCH")
                    if e in {i.identifier for i in
                             bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items})

# The cheapest correction (the tests check plumbing, not quality).
CHEAP = {"preset": "FAST", "use_custom": True, "epochs": 1, "window": 5, "setting": "D",
         "threads": 1}
CHEAP_CLI = ["--preset", "fast", "--epochs", "1", "--window", "5", "--setting", "D",
             "--threads", "1"]


def test_dir(name):
    base = os.environ.get("SSPC_TEST_DIR")
    if base:
        path = os.path.join(base, name)
        shutil.rmtree(path, ignore_errors=True)
        os.makedirs(path)
        return path
    return tempfile.mkdtemp(prefix="sspc_%s_" % name)


def require_user_scripts():
    if not os.environ.get("BLENDER_USER_SCRIPTS"):
        raise SystemExit("set BLENDER_USER_SCRIPTS to a scratch folder (ctest does) so that "
                         "installing the add-on does not touch your Blender configuration")


def make_zip(folder):
    spec = importlib.util.spec_from_file_location("sspc_make_zip",
                                                  os.path.join(ADDON_DIR, "make_zip.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.make_zip(os.path.join(folder, ADDON_NAME + ".zip"), ADDON_NAME)


def install_addon(folder):
    """Installs the add-on from a zip (as a user would) and enables it; returns the package."""
    import addon_utils
    require_user_scripts()
    os.makedirs(os.path.join(os.environ["BLENDER_USER_SCRIPTS"], "addons"), exist_ok=True)
    zip_path = make_zip(folder)
    result = bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    assert result == {"FINISHED"}, result
    addon_utils.modules_refresh()
    errors = []
    mod = addon_utils.enable(ADDON_NAME, default_set=True, handle_error=errors.append)
    if errors or mod is None:
        raise AssertionError("enabling the add-on failed: %r" % errors)
    return sys.modules[ADDON_NAME]


def disable_addon():
    import addon_utils
    addon_utils.disable(ADDON_NAME, default_set=True)


def make_scene(size=64, samples=8, compositor="BILATERAL"):
    """The factory scene (cube, light, camera) plus a floor, in Cycles at size x size, with
    a compositor Bilateral Blur as the 'denoiser' (compositor=None: no compositor)."""
    scene = bpy.context.scene
    bpy.ops.mesh.primitive_plane_add(size=20, location=(0, 0, -1))
    mat = bpy.data.materials.new("checker")
    mat.use_nodes = True
    nt = mat.node_tree
    checker = nt.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 8.0
    nt.links.new(checker.outputs["Color"], nt.nodes["Principled BSDF"].inputs["Base Color"])
    bpy.context.active_object.data.materials.append(mat)

    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x = r.resolution_y = size
    r.resolution_percentage = 100
    r.use_compositing = True
    r.image_settings.file_format = "PNG"  # the user's format: the add-on must restore it
    r.image_settings.color_depth = "8"
    r.filepath = os.path.join(tempfile.gettempdir(), "sspc_untouched_")
    c = scene.cycles
    c.device = "CPU"
    c.samples = samples
    c.seed = 7
    c.use_adaptive_sampling = False
    # On, as users have it; without a Cycles denoiser (Debian's build) the compositor filter
    # is the route then. With OpenImageDenoise, Cycles' would be the route: a scene whose
    # denoiser is the compositor's has Cycles' off.
    c.use_denoising = not (compositor and CYCLES_HAS_OIDN)
    scene.frame_start, scene.frame_end = 1, 3
    scene.frame_set(1)
    if compositor:
        build_compositor(scene, compositor)
    return scene


#: The final output node of the compositor (Blender 5.0: the node group's output).
GROUPS = bpy.app.version >= (5, 0, 0)
COMPOSITE = "NodeGroupOutput" if GROUPS else "CompositorNodeComposite"
#: The ambient occlusion pass as this Blender names it in a multilayer EXR.
AO_PASS = "Ambient Occlusion" if GROUPS else "AO"


def set_compositing(scene, on):
    """Turns compositing on or off as the user does: Post Processing > Compositing, and
    before 5.0 Use Nodes (5.0 has no such switch)."""
    scene.render.use_compositing = on
    if not GROUPS:
        scene.use_nodes = on


def compositing_on(scene):
    return scene.render.use_compositing and (GROUPS or scene.use_nodes)


@contextlib.contextmanager
def without_compositor_nodes(scene):
    """No compositing nodes with compositing on: Use Nodes off (5.0: no compositing node
    group), put back afterwards."""
    if not GROUPS:
        scene.use_nodes = False
        try:
            yield
        finally:
            scene.use_nodes = True
        return
    group = scene.compositing_node_group
    scene.compositing_node_group = None
    try:
        yield
    finally:
        scene.compositing_node_group = group


def compositor_tree(scene):
    """The scene's compositing node tree, turned on (5.0: its node group, made if none)."""
    if not GROUPS:
        scene.use_nodes = True
        return scene.node_tree
    if scene.compositing_node_group is None:
        scene.compositing_node_group = bpy.data.node_groups.new("Compositor Nodes",
                                                                "CompositorNodeTree")
    tree = scene.compositing_node_group
    if not any(i.item_type == "SOCKET" and i.in_out == "OUTPUT" for i in tree.interface.items_tree):
        tree.interface.new_socket("Image", in_out="OUTPUT", socket_type="NodeSocketColor")
    return tree


def build_compositor(scene, kind="BILATERAL"):
    tree = compositor_tree(scene)
    tree.nodes.clear()
    rl = tree.nodes.new("CompositorNodeRLayers")
    comp = tree.nodes.new(COMPOSITE)
    if kind == "BILATERAL":
        bil = tree.nodes.new("CompositorNodeBilateralblur")
        if hasattr(bil, "sigma_color"):
            bil.sigma_color, bil.sigma_space, bil.iterations = 0.3, 5.0, 1
        else:  # 5.0: the settings are inputs
            bil.inputs["Threshold"].default_value, bil.inputs["Size"].default_value = 0.3, 5
        tree.links.new(rl.outputs["Image"], bil.inputs["Image"])
        tree.links.new(bil.outputs["Image"], comp.inputs["Image"])
    else:  # "PASSTHROUGH": the compositor does nothing
        tree.links.new(rl.outputs["Image"], comp.inputs["Image"])
    return tree


def configure(scene, **overrides):
    s = scene.sspc
    for key, value in dict(CHEAP, **overrides).items():
        setattr(s, key, value)
    return s


def expect_render_failure(addon, failing_render):
    """Runs sspc.render_frame with the add-on's seed_render.render_still replaced by
    `failing_render` (which raises RuntimeError("simulated ...")), and checks that the error
    reaches the caller; the real render_still is back afterwards."""
    real = addon.seed_render.render_still
    addon.seed_render.render_still = failing_render
    try:
        bpy.ops.sspc.render_frame()
    except RuntimeError as e:
        assert "simulated" in str(e), e
    else:
        raise AssertionError("the error did not reach the caller")
    finally:
        addon.seed_render.render_still = real


def scene_state(scene):
    """Every scene setting the add-on may change while rendering."""
    r, c, im = scene.render, scene.cycles, scene.render.image_settings
    state = {
        "frame": scene.frame_current, "filepath": r.filepath,
        "use_file_extension": r.use_file_extension, "file_format": im.file_format,
        "color_depth": im.color_depth, "color_mode": im.color_mode,
        "exr_codec": im.exr_codec, "samples": c.samples, "seed": c.seed,
        "use_denoising": c.use_denoising, "use_animated_seed": c.use_animated_seed,
    }
    for vl in scene.view_layers:
        state["%s.denoising_store_passes" % vl.name] = vl.cycles.denoising_store_passes
        state["%s.use_denoising" % vl.name] = vl.cycles.use_denoising
        state["%s.use_pass_ambient_occlusion" % vl.name] = vl.use_pass_ambient_occlusion
        state["%s.use_pass_combined" % vl.name] = vl.use_pass_combined
    return state


def assert_state(scene, before, when=""):
    after = scene_state(scene)
    diff = {k: (before.get(k), after.get(k)) for k in set(before) | set(after)
            if before.get(k) != after.get(k)}
    assert not diff, "scene settings not restored%s: %s" % (when, diff)


def read_exr(path):
    """{channel name: H x W float32 array} of every part of an EXR (OpenImageIO's Python
    module; Blender 5.0 writes a part per pass)."""
    import OpenImageIO as oiio
    channels = {}
    for part in range(oiio.ImageInput.open(path).spec().get_int_attribute("oiio:subimages", 1)):
        buf = oiio.ImageBuf(path, part, 0)
        if buf.has_error:
            raise AssertionError("cannot read %s: %s" % (path, buf.geterror()))
        pixels = buf.get_pixels(oiio.FLOAT)
        for i, name in enumerate(buf.spec().channelnames):
            channels[name] = pixels[:, :, i].copy()
    return channels


def leftovers(folder):
    """Temporary files or folders the add-on or the module left in `folder`."""
    return sorted(n for n in os.listdir(folder) if n.startswith(".") or ".tmp" in n)


class Checks:
    """Runs test functions, prints each outcome, exits non-zero when one failed."""

    def __init__(self):
        self.failed = []
        self.passed = 0

    def run(self, fn, *args):
        t = time.perf_counter()
        print("---- %s" % fn.__name__, flush=True)
        try:
            fn(*args)
        except Exception:
            traceback.print_exc()
            self.failed.append(fn.__name__)
            print("FAIL %s (%.1f s)" % (fn.__name__, time.perf_counter() - t), flush=True)
        else:
            self.passed += 1
            print("ok   %s (%.1f s)" % (fn.__name__, time.perf_counter() - t), flush=True)

    def finish(self):
        print("%d passed, %d failed %s" % (self.passed, len(self.failed), self.failed or ""),
              flush=True)
        sys.stdout.flush()
        if RUNNING_AS_MODULE:
            # bpy 4.5 as a module can hang in a static destructor at exit (its delayed-close
            # thread waits on a condition variable being destroyed): leave without them.
            sys.stderr.flush()
            os._exit(1 if self.failed else 0)
        if self.failed:
            sys.exit(1)
