# SPDX-License-Identifier: GPL-3.0-or-later
"""The Blender versions the add-on supports (blender_version.py): a Blender too old gets a
message naming the versions, not a traceback; a newer one runs with a warning."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

WORK = common.test_dir("versions")
addon = common.install_addon(WORK)
scene = common.make_scene(size=16, samples=2)


def test_this_blender_is_supported_and_tested():
    assert addon.blender_version.unsupported() is None
    assert addon.blender_version.untested() is None, bpy.app.version_string


def test_older_is_refused_and_newer_warned_about():
    assert addon.blender_version.unsupported((3, 3, 1)) == \
        "SSPC needs Blender 3.4.0 or newer; this is Blender 3.3.1"
    assert addon.blender_version.unsupported((3, 4, 0)) is None
    warning = addon.blender_version.untested((5, 1, 0))
    assert warning.startswith("SSPC was tested up to Blender 5.0; this is Blender 5.1.0"), warning
    assert addon.blender_version.untested((5, 0, 9)) is None


def test_an_operator_in_a_blender_too_old_reports_the_message():
    real = addon.blender_version.unsupported
    addon.blender_version.unsupported = lambda: real((3, 3, 1))
    try:
        bpy.ops.sspc.render_frame()
    except RuntimeError as e:
        message = str(e)
    else:
        raise AssertionError("ran in a Blender it does not support")
    finally:
        addon.blender_version.unsupported = real
    assert "SSPC needs Blender 3.4.0 or newer; this is Blender 3.3.1" in message, message
    assert "Traceback" not in message, message


checks = common.Checks()
checks.run(test_this_blender_is_supported_and_tested)
checks.run(test_older_is_refused_and_newer_warned_about)
checks.run(test_an_operator_in_a_blender_too_old_reports_the_message)
checks.finish()
