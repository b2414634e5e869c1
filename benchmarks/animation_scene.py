#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Renders the animation of the temporal study (issue 18) in official Blender 4.5 (bpy): a
textured room, a glossy metal ball rolling across it and a glossy cube turning, the camera
orbiting, 24 frames by default.

    .venv/bin/python benchmarks/animation_scene.py --out DIR [--frames 1-24] [--size 256] \\
        [--budgets 32 128] [--ref-spp 512]

Per frame F and budget N, into DIR/anim/: anim_fFFFF_<N>spp_A.exr and _B.exr (seeds 10F+1
and 10F+2, N/2 samples each: a new pair per frame, as Cycles' animated seed gives), with
ViewLayer.Noisy Image, ViewLayer.Combined denoised by Cycles' OpenImageDenoise, the Denoising
Data passes, the Vector pass (motion vectors) and Composite.Combined (a Bilateral Blur, the
second denoiser of benchmarks/validation_scenes.py); and the reference as two halves
anim_fFFFF_ref_A.exr and _ref_B.exr (seeds 1000 + F and 3000 + F, --ref-spp / 2 samples each,
no denoising): their mean is the reference, and their difference measures its own noise,
which the study takes out of every error (benchmarks/animation_study.py). manifest.json says
what it is and how long each file took.
Files already there are not rendered again, so an interrupted run resumes.
"""

import argparse
import math
import os
import sys

import bpy

import validation_scenes as vs  # the same render set-up, materials and helpers


def parse_frames(text):
    first, _, last = text.partition("-")
    return range(int(first), int(last or first) + 1)


# The shot: its motion is keyed over these frames whatever --frames renders of it.
SHOT = range(1, 25)


def build():
    frames = SHOT
    s = bpy.context.scene
    s.frame_start, s.frame_end = frames[0], frames[-1]
    vs.room(half=2.5, height=2.6)
    ball = vs.add("uv_sphere", (-1.4, -0.4, 0.35), mat=vs.material(
        "ball", "metal", (0.95, 0.75, 0.45), roughness=0.15), radius=0.35)
    cube = vs.add("cube", (0.9, 0.6, 0.4), (0.4, 0.4, 0.4), vs.material(
        "cube", color=(0.15, 0.35, 0.8), roughness=0.2, texture_scale=6))
    for ob, path, turn in ((ball, ((-1.4, -0.4, 0.35), (1.2, -0.6, 0.35)), None),
                           (cube, None, (0.0, math.radians(90)))):
        for f, t in ((frames[0], 0.0), (frames[-1], 1.0)):
            if path:
                ob.location = [a + t * (b - a) for a, b in zip(*path)]
                ob.keyframe_insert("location", frame=f)
            if turn:
                ob.rotation_euler = (0, 0, turn[0] + t * (turn[1] - turn[0]))
                ob.keyframe_insert("rotation_euler", frame=f)
    # Lit mostly by bounces (an area light facing the ceiling, a small warm point light, a
    # dim sky): direct light alone leaves OIDN little bias to correct.
    vs.light("AREA", (0.0, 0.8, 1.3), 150.0, size=0.5, rotation=(math.pi, 0.0, 0.0))
    vs.light("POINT", (-1.8, 1.8, 1.6), 25.0, size=0.05, color=(1.0, 0.85, 0.7))
    vs.world(0.05)
    cam = vs.camera((0.0, -4.2, 1.6), (0.0, 0.0, 0.5), lens=30)
    # The camera orbits 25 degrees about the room's centre over the shot.
    for f, t in ((frames[0], 0.0), (frames[-1], 1.0)):
        angle = math.radians(-12.5 + 25.0 * t)
        cam.location = (4.2 * math.sin(angle), -4.2 * math.cos(angle), 1.6)
        cam.rotation_euler = (math.radians(75), 0.0, angle)
        cam.keyframe_insert("location", frame=f)
        cam.keyframe_insert("rotation_euler", frame=f)
    for ob in (ball, cube, cam):  # constant speed: no easing at the ends
        for curve in ob.animation_data.action.fcurves:
            for key in curve.keyframe_points:
                key.interpolation = "LINEAR"
    # validation_scenes' 12 bounces are for its caustics; a closed room converges at 8.
    s.cycles.max_bounces = 8
    s.render.use_motion_blur = False  # the Vector pass needs it off
    s.view_layers[0].use_pass_vector = True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--frames", type=parse_frames, default=SHOT,
                    help="which frames of the shot (1-24) to render")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--budgets", type=int, nargs="+", default=[32, 128])
    ap.add_argument("--ref-spp", type=int, default=512)
    args = ap.parse_args()
    folder = os.path.join(args.out, "anim")
    os.makedirs(folder, exist_ok=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    vs.setup(args.size)
    build()
    path = os.path.join(folder, "manifest.json")
    times = vs.rendered_seconds(path)
    for frame in args.frames:
        bpy.context.scene.frame_set(frame)
        jobs = [("anim_f%04d_ref_%s.exr" % (frame, h), args.ref_spp // 2, seed + frame, False)
                for h, seed in (("A", 1000), ("B", 3000))]
        for n in args.budgets:
            jobs += [("anim_f%04d_%dspp_%s.exr" % (frame, n, h), n // 2, 10 * frame + k, True)
                     for h, k in (("A", 1), ("B", 2))]
        for file, samples, seed, denoise in jobs:
            target = os.path.join(folder, file)
            if not os.path.isfile(target):
                times[file] = vs.render(target, samples, seed, denoise)
                print("anim: %s (%d samples) in %.0f s" % (file, samples, times[file]),
                      flush=True)
        manifest = {"scene": "anim", "split": "temporal",
                    "description": __doc__.split("\n")[0],
                    "blender_version": bpy.app.version_string, "resolution": [args.size] * 2,
                    "frames": [SHOT[0], SHOT[-1]], "budgets": args.budgets,
                    "ref_spp": args.ref_spp, "noisy": vs.NOISY_PASS,
                    "vector": "ViewLayer.Vector", "denoisers": vs.DENOISERS,
                    "render_seconds": times}
        vs.write_manifest(path, manifest)  # after every frame: progress survives a stop


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)  # bpy 4.5 as a module can hang in its static destructors at exit
