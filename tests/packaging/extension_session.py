# SPDX-License-Identifier: GPL-3.0-or-later
"""Inside a clean Blender 4.5 (.venv-bpy-clean: bpy and numpy only, no PYTHONPATH, a new
BLENDER_USER_RESOURCES): installs the extension package through Blender's own route
(extensions.package_install_files, as Install from Disk does), checks that it is enabled and
imports the bundled sspc module with no preference set, renders -> corrects -> writes a frame,
then uninstalls it (extensions.package_uninstall) and checks that the add-on's files and the
wheel's site-packages contents are gone. Driven by test_extension.py, which reads the EXR:

    python extension_session.py EXTENSION_ZIP WORK_DIR
"""

import importlib.util
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "blender"))
import common  # noqa: E402

ZIP, WORK = sys.argv[1], sys.argv[2]
PKG_ID = os.path.basename(ZIP).split("-")[0]
REPO = "user_default"
MODULE = "bl_ext.%s.%s" % (REPO, PKG_ID)
result = {}


def site_packages():
    """Where Blender installs extensions' wheels (on sys.path)."""
    local = bpy.utils.user_resource("EXTENSIONS", path=".local")
    return os.path.join(local, "lib", "python%d.%d" % sys.version_info[:2], "site-packages")


def sspc_entries():
    folder = site_packages()
    return sorted(n for n in os.listdir(folder) if n.startswith("sspc")) \
        if os.path.isdir(folder) else []


def test_clean_start():
    assert "PYTHONPATH" not in os.environ, os.environ["PYTHONPATH"]
    assert importlib.util.find_spec("sspc") is None, "sspc importable before the install"
    assert os.environ["BLENDER_USER_RESOURCES"] in bpy.utils.user_resource("EXTENSIONS")
    assert not sspc_entries(), sspc_entries()


def test_install_and_enable():
    res = bpy.ops.extensions.package_install_files(filepath=ZIP, repo=REPO,
                                                   enable_on_install=True)
    assert res == {"FINISHED"}, res
    assert MODULE in bpy.context.preferences.addons, list(bpy.context.preferences.addons.keys())
    installed = os.path.join(bpy.utils.user_resource("EXTENSIONS", path=REPO), PKG_ID)
    assert os.path.isfile(os.path.join(installed, "__init__.py")), installed
    result["installed"] = installed
    # The wheel's package, its libraries and its metadata, where Blender put them.
    entries = sspc_entries()
    assert "sspc" in entries and any(e.endswith(".dist-info") for e in entries), entries
    result["site_packages"] = [os.path.join(site_packages(), e) for e in entries]
    addon = sys.modules[MODULE]
    assert addon.backend.preferences().module_path == ""  # nothing configured
    ok, text = addon.backend.describe()
    assert ok, text
    import sspc
    assert os.path.dirname(os.path.dirname(sspc.__file__)) == site_packages(), sspc.__file__
    result["sspc_file"] = sspc.__file__


def test_render_correct_write():
    scene = common.make_scene(size=32, samples=4)
    output = os.path.join(WORK, "frame", "shot_")
    common.configure(scene, output_path=output)
    res = bpy.ops.sspc.render_frame()
    assert res == {"FINISHED"}, res
    result["output"] = output + "0001.exr"
    assert os.path.isfile(result["output"]), os.listdir(os.path.dirname(output))


def test_uninstall():
    res = bpy.ops.extensions.package_uninstall(
        repo_directory=bpy.utils.user_resource("EXTENSIONS", path=REPO), pkg_id=PKG_ID)
    assert res == {"FINISHED"}, res
    assert MODULE not in bpy.context.preferences.addons
    left = [p for p in [result.get("installed")] + result.get("site_packages", [])
            if p and os.path.exists(p)]
    assert not left, "left after the uninstall: %s" % left
    assert not sspc_entries(), sspc_entries()


checks = common.Checks()
for test in (test_clean_start, test_install_and_enable, test_render_correct_write,
             test_uninstall):
    checks.run(test)
with open(os.path.join(WORK, "session.json"), "w") as f:
    json.dump(dict(result, failed=checks.failed), f, indent=1)
checks.finish()
