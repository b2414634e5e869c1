# SPDX-License-Identifier: GPL-3.0-or-later
"""Saves the farm tests' scene: the add-on tests' scene (tests/blender/common.py: Cycles, a
compositor Bilateral Blur as the denoiser) over frames 1-FRAMES (default 4), its cube moving.

    blender -b --factory-startup --python tests/farm/make_scene.py -- OUT.blend \
        [SIZE SAMPLES [FRAMES]]
"""

import os
import sys

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "blender"))
import common  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
size, samples = (int(a) for a in args[1:3]) if len(args) >= 3 else (64, 32)
scene = common.make_scene(size=size, samples=samples)
scene.frame_start, scene.frame_end = 1, 4
cube = bpy.data.objects["Cube"]
for frame, x in ((1, -1.0), (4, 1.0)):
    cube.location.x = x
    cube.keyframe_insert("location", index=0, frame=frame)
scene.render.filepath = "//out/f_####"
bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args[0]))
