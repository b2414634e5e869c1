# SPDX-License-Identifier: GPL-3.0-or-later
"""Inside a Blender older than the extension's blender_version_min (Debian's 3.4), which knows
no extensions and installs the extension package's zip as a legacy add-on: enabling it fails
with the message that it needs Blender 4.2 and where the legacy zip comes from, and registers
nothing. Driven by test_extension.py:

    blender -b --factory-startup --python-exit-code 1 --python legacy_blender_session.py -- ZIP
"""

import os
import sys

import addon_utils
import bpy

ZIP = sys.argv[sys.argv.index("--") + 1]
NAME = os.path.basename(ZIP).split("-")[0]  # the zip's one folder: the extension's id

assert bpy.app.version < (4, 2, 0), bpy.app.version_string
assert bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True) == {"FINISHED"}
addon_utils.modules_refresh()
errors = []
module = addon_utils.enable(NAME, default_set=True, handle_error=errors.append)
assert module is None and len(errors) == 1, (module, errors)
message = str(errors[0])
print("enabling %s failed with: %s" % (NAME, message))
for part in ("needs Blender 4.2 or later", "this is Blender %d.%d" % bpy.app.version[:2],
             "Blender 3.4-4.1 use the legacy zip made by blender_addon/make_zip.py"):
    assert part in message, "%r not in %r" % (part, message)
assert NAME not in bpy.context.preferences.addons
assert not hasattr(bpy.types, "SSPC_OT_render_frame")
print("ok: Blender %s refuses the extension package clearly" % bpy.app.version_string)
