# SPDX-License-Identifier: GPL-3.0-or-later
"""What differs between the Blender versions the add-on supports, and which those are.

Tested (README, "Tested Blender versions"): Debian's 3.4, the official 4.5 LTS and 5.0 (as the
bpy module). Older versions are refused with a message; newer ones run, with a warning,
because their Python API may have changed again.
"""

import os
import re

import bpy

OLDEST = (3, 4, 0)
NEWEST_TESTED = (5, 0)

#: Blender 5.0: the compositor is a node group of the scene, its output the Group Output.
GROUPS = bpy.app.version >= (5, 0, 0)
#: The compositor's final output node as the user sees it, and how its nodes are switched on.
OUTPUT_NODE = "Group Output" if GROUPS else "Composite"
USE_NODES = "a compositing node group" if GROUPS else "Use Nodes"


def _text(version):
    return ".".join(str(v) for v in version)


def unsupported(version=None):
    """A message for a Blender too old for the add-on, else None (`version`: this one's)."""
    version = tuple(version or bpy.app.version)
    if version < OLDEST:
        return ("SSPC needs Blender %s or newer; this is Blender %s"
                % (_text(OLDEST), _text(version)))
    return None


def untested(version=None):
    """A warning for a Blender newer than any the add-on was tested with, else None."""
    version = tuple(version or bpy.app.version)
    if version[:2] > NEWEST_TESTED:
        return ("SSPC was tested up to Blender %s; this is Blender %s, whose Python API may "
                "differ (report problems with the Blender version)"
                % (_text(NEWEST_TESTED), _text(version)))
    return None


_HERE = os.path.dirname(os.path.abspath(__file__))


def _extension_minimum():
    """blender_version_min of the manifest beside this file (a regex: Blender 3.4-4.0's Python
    3.10 has no tomllib)."""
    with open(os.path.join(_HERE, "blender_manifest.toml"), encoding="utf-8") as f:
        m = re.search(r'^blender_version_min\s*=\s*"([\d.]+)"', f.read(), re.M)
    return tuple(int(v) for v in m.group(1).split("."))


def extension_too_old(version=None):
    """A message when this folder is the extension package (scripts/build_extension.py: it
    bundles the module's wheel in wheels/, which only Blender 4.2+ installs) and a Blender
    older than the manifest's minimum installed it as a legacy add-on; else None."""
    if not os.path.isdir(os.path.join(_HERE, "wheels")):
        return None
    version = tuple(version or bpy.app.version)
    minimum = _extension_minimum()
    if version >= minimum:
        return None
    newest_legacy = (minimum[0], minimum[1] - 1) if minimum[1] else (minimum[0] - 1,)
    return ("SSPC: this extension package needs Blender %s or later (blender_version_min of "
            "its blender_manifest.toml); this is Blender %s. For Blender %s-%s use the legacy "
            "zip made by blender_addon/make_zip.py"
            % (_text(minimum[:2]), _text(version), _text(OLDEST[:2]), _text(newest_legacy)))
