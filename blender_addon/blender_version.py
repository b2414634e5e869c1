# SPDX-License-Identifier: GPL-3.0-or-later
"""What differs between the Blender versions the add-on supports, and which those are.

Tested (README, "Tested Blender versions"): Debian's 3.4, the official 4.5 LTS and 5.0 (as the
bpy module). Older versions are refused with a message; newer ones run, with a warning,
because their Python API may have changed again.
"""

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
