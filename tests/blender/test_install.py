# SPDX-License-Identifier: GPL-3.0-or-later
"""Install the add-on from a zip, enable, disable, enable again; the module is found through
the add-on preference; bl_info and blender_manifest.toml agree."""

import os
import sys
import tomllib

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

WORK = common.test_dir("install")

OPERATORS = ("render_frame", "render_animation", "correct_files", "write_slurm_graph", "cancel")
CLASSES = ("SSPC_PT_post_correction", "SSPC_PT_post_correction_render", "SSPC_PT_render_farm",
           "SSPC_OT_render_frame", "SSPC_OT_render_animation", "SSPC_OT_correct_files",
           "SSPC_OT_write_slurm_graph", "SSPC_OT_cancel")


def registered():
    return {name: hasattr(bpy.types, name) for name in CLASSES}


def test_install_enable_disable():
    import addon_utils
    assert not any(registered().values())
    addon = common.install_addon(WORK)
    installed = os.path.join(os.environ["BLENDER_USER_SCRIPTS"], "addons", common.ADDON_NAME)
    assert os.path.isfile(os.path.join(installed, "__init__.py")), installed
    assert not os.path.exists(os.path.join(installed, "make_zip.py"))
    assert addon_utils.check(common.ADDON_NAME) == (True, True)
    assert all(registered().values()), registered()
    for op in OPERATORS:
        assert hasattr(bpy.ops.sspc, op), op
    scene = bpy.context.scene
    s = scene.sspc
    assert s.preset == "BALANCED" and not s.enabled and s.output_mode == "ADD_PASS"
    assert bpy.types.SSPC_OT_render_frame.bl_label == "Render Post-Corrected Frame"
    # The panel's draw and the status bar's draw run without errors.
    s.enabled = True
    ui = addon.ui
    assert ui.draw_render_menu in bpy.types.TOPBAR_MT_render._dyn_ui_initialize()
    assert ui.draw_status in bpy.types.STATUSBAR_HT_header._dyn_ui_initialize()

    common.disable_addon()
    assert addon_utils.check(common.ADDON_NAME) == (False, False)
    assert not any(registered().values()), registered()
    assert not hasattr(scene, "sspc")
    assert ui.draw_status not in bpy.types.STATUSBAR_HT_header._dyn_ui_initialize()

    # Enable again (the settings come back), and off again.
    addon_utils.enable(common.ADDON_NAME, default_set=True)
    assert all(registered().values()) and scene.sspc.enabled is True
    common.disable_addon()
    assert not any(registered().values())


def test_module_found_through_preference():
    """With the module's folder only in the add-on preference (not on sys.path), the add-on
    puts it on sys.path and imports it."""
    module_dir = os.environ.get("SSPC_TEST_MODULE_DIR")
    if not module_dir:
        print("skipped: SSPC_TEST_MODULE_DIR not set")
        return
    import addon_utils
    if "sspc" in sys.modules or any(os.path.isdir(os.path.join(p, "sspc"))
                                    for p in sys.path if p):
        print("skipped: sspc is importable without the preference (installed?)")
        return
    addon = common.install_addon(WORK)
    ok, text = addon.backend.describe()
    assert not ok and "PYTHONPATH" in text and "preferences" in text, text
    prefs = bpy.context.preferences.addons[common.ADDON_NAME].preferences
    prefs.module_path = os.path.join(module_dir, "sspc")  # the package folder works too
    ok, text = addon.backend.describe()
    assert ok, text
    assert os.path.realpath(module_dir) in map(os.path.realpath, sys.path)
    import sspc
    assert os.path.realpath(os.path.dirname(sspc.__file__)) == \
        os.path.realpath(os.path.join(module_dir, "sspc"))
    common.disable_addon()
    assert os.path.realpath(module_dir) not in map(os.path.realpath, sys.path)
    assert addon_utils.check(common.ADDON_NAME)[0] is False


def test_manifest_matches_bl_info():
    with open(os.path.join(common.ADDON_DIR, "blender_manifest.toml"), "rb") as f:
        manifest = tomllib.load(f)
    src = open(os.path.join(common.ADDON_DIR, "__init__.py")).read()
    import ast
    tree = ast.parse(src)
    info = next(ast.literal_eval(node.value) for node in tree.body
                if isinstance(node, ast.Assign) and node.targets[0].id == "bl_info")
    assert manifest["version"] == ".".join(map(str, info["version"])), manifest["version"]
    assert manifest["name"] == info["name"]
    assert manifest["type"] == "add-on" and manifest["schema_version"] == "1.0.0"
    assert tuple(info["blender"]) <= (3, 4, 0)


checks = common.Checks()
checks.run(test_manifest_matches_bl_info)
checks.run(test_install_enable_disable)
checks.run(test_module_found_through_preference)
checks.finish()
