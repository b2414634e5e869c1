# SPDX-License-Identifier: GPL-3.0-or-later
"""Finding and importing the `sspc` Python module.

Search order: sys.path as Blender starts it (PYTHONPATH on Debian's Blender, or official
builds started with --python-use-system-env; a module installed into Blender's Python; in
the extension package, scripts/build_extension.py, the wheel it bundles, which Blender 4.2+
installs into its extensions' site-packages, on sys.path: nothing to configure), then
the folder in the environment variable SSPC_MODULE_PATH, then the folder named in the add-on
preferences. A named folder may be the one that holds `sspc/` (e.g. build/python of a CMake
build tree, or a site-packages directory) or the `sspc` package folder itself; it is inserted
at the front of sys.path.
"""

import os
import sys

import bpy

ADDON_PACKAGE = __package__

_module = None
_inserted = []  # folders this add-on put on sys.path


class ModuleMissing(RuntimeError):
    """The sspc module cannot be imported; the message says how to make it importable."""


def preferences():
    addon = bpy.context.preferences.addons.get(ADDON_PACKAGE)
    return addon.preferences if addon is not None else None


def _normalise(folder):
    folder = os.path.abspath(bpy.path.abspath(folder.strip()))
    # The package folder itself (".../python/sspc") -> the folder that holds it.
    if os.path.basename(folder) == "sspc" and os.path.isfile(os.path.join(folder, "__init__.py")):
        folder = os.path.dirname(folder)
    return folder


def configured_folders():
    folders = []
    env = os.environ.get("SSPC_MODULE_PATH", "")
    folders += [f for f in env.split(os.pathsep) if f.strip()]
    prefs = preferences()
    if prefs is not None and prefs.module_path.strip():
        folders.append(prefs.module_path)
    return [_normalise(f) for f in folders]


def add_folder(folder):
    """Put `folder` (holding the sspc package) at the front of sys.path."""
    folder = _normalise(folder)
    if folder not in sys.path:
        sys.path.insert(0, folder)
        _inserted.append(folder)
    return folder


def apply_preferences():
    for folder in reversed(configured_folders()):
        add_folder(folder)


def forget():
    """Drop the cached module so that the next get() imports again (after a path change)."""
    global _module
    _module = None


def get():
    """The imported sspc module; ModuleMissing with instructions when it cannot be imported."""
    global _module
    if _module is not None:
        return _module
    apply_preferences()
    try:
        import sspc
    except ImportError as e:
        tried = ", ".join(configured_folders()) or "none"
        raise ModuleMissing(
            "The sspc Python module cannot be imported (%s). Build it (CMake target "
            "sspc_python) for the Python that Blender runs (%d.%d) and either install it "
            "(cmake --install) or name its folder (e.g. <build>/python) in the add-on "
            "preferences, in SSPC_MODULE_PATH or in PYTHONPATH; in Blender 4.2+, the "
            "extension package (scripts/build_extension.py) bundles it. Folders named: %s."
            % (e, sys.version_info[0], sys.version_info[1], tried)) from e
    missing = [n for n in ("correct_files", "Cancelled", "presets") if not hasattr(sspc, n)]
    if missing:
        raise ModuleMissing("The sspc module at %s lacks %s (built without oiio_plugin, or "
                            "too old)" % (getattr(sspc, "__file__", "?"), ", ".join(missing)))
    _module = sspc
    return sspc


def describe():
    """(ok, text) for the panel and the preferences; never raises."""
    try:
        m = get()
    except ModuleMissing as e:
        return False, str(e)
    return True, "sspc %s (%s)" % (getattr(m, "__version__", "?"),
                                   os.path.dirname(getattr(m, "__file__", "?")))


def unregister():
    global _module
    _module = None
    for folder in _inserted:
        if folder in sys.path:
            sys.path.remove(folder)
    _inserted.clear()
