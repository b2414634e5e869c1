#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Renders the validation set: scenes the presets were not tuned on (issue 22), in official
Blender 4.5 (bpy), each stressing what ../shared/data's four do not.

    .venv/bin/python benchmarks/validation_scenes.py --out DIR [--scenes fur ...] \\
        [--size 256] [--budgets 32 128] [--ref-spp 2048]

Per scene and budget N, into DIR/<scene>/: <scene>_<N>spp_A.exr and _B.exr (seeds 1 and 2, N/2
samples each) holding ViewLayer.Noisy Image, ViewLayer.Combined denoised by Cycles'
OpenImageDenoise (albedo + normal, prefilter Accurate), the Denoising Data passes, and
Composite.Combined: a compositor Bilateral Blur of the noisy image (the second denoiser); and
<scene>_ref.exr (seed 1000, --ref-spp samples, no denoising). A manifest.json says what each
scene is. Files already there are not rendered again. Tune nothing on these: they are for
judging (benchmarks/RESULTS.md).
"""

import argparse
import json
import math
import os
import sys
import time

import bpy

SCENES = {}


def scene(name, what):
    def register(build):
        SCENES[name] = (what, build)
        return build
    return register


# -- materials and objects

def material(name, kind="diffuse", color=(0.8, 0.8, 0.8), roughness=0.5, **extra):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    if kind == "glass":
        bsdf = nt.nodes.new("ShaderNodeBsdfGlass")
        bsdf.inputs["Roughness"].default_value = roughness
        bsdf.inputs["IOR"].default_value = 1.5
    elif kind == "emission":
        bsdf = nt.nodes.new("ShaderNodeEmission")
        bsdf.inputs["Strength"].default_value = extra.get("strength", 10.0)
    else:
        bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
        bsdf.inputs["Roughness"].default_value = roughness
        bsdf.inputs["Metallic"].default_value = 1.0 if kind == "metal" else 0.0
    bsdf.inputs["Color" if kind in ("glass", "emission") else "Base Color"].default_value = \
        (*color, 1.0)
    if "texture_scale" in extra:  # a fine checker times noise on the colour
        checker = nt.nodes.new("ShaderNodeTexChecker")
        checker.inputs["Scale"].default_value = extra["texture_scale"]
        checker.inputs["Color1"].default_value = (*color, 1.0)
        checker.inputs["Color2"].default_value = (0.05, 0.05, 0.06, 1.0)
        nt.links.new(checker.outputs["Color"], bsdf.inputs["Base Color"])
    nt.links.new(bsdf.outputs[0], out.inputs["Surface"])
    return mat


def add(kind, location=(0, 0, 0), scale=(1, 1, 1), mat=None, **kw):
    getattr(bpy.ops.mesh, "primitive_%s_add" % kind)(location=location, **kw)
    ob = bpy.context.active_object
    ob.scale = scale
    if mat:
        ob.data.materials.append(mat)
    if kind in ("uv_sphere", "cylinder"):
        for poly in ob.data.polygons:
            poly.use_smooth = True
    return ob


def light(kind, location, energy, size=0.1, rotation=(0, 0, 0), color=(1, 1, 1)):
    data = bpy.data.lights.new(kind.lower(), type=kind)
    data.energy = energy
    data.color = color
    if kind in ("POINT", "SPOT"):
        data.shadow_soft_size = size
    elif kind == "AREA":
        data.size = size
    ob = bpy.data.objects.new(kind.lower(), data)
    ob.location, ob.rotation_euler = location, rotation
    bpy.context.scene.collection.objects.link(ob)
    return ob


def camera(location, look_at, lens=35.0):
    import mathutils
    data = bpy.data.cameras.new("camera")
    data.lens = lens
    ob = bpy.data.objects.new("camera", data)
    bpy.context.scene.collection.objects.link(ob)
    ob.location = location
    direction = mathutils.Vector(look_at) - mathutils.Vector(location)
    ob.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    bpy.context.scene.camera = ob
    return ob


def world(strength, color=(0.05, 0.06, 0.08)):
    w = bpy.data.worlds.new("world")
    w.use_nodes = True
    bg = w.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (*color, 1.0)
    bg.inputs["Strength"].default_value = strength
    bpy.context.scene.world = w


def room(half=2.0, height=2.5, colour=(0.7, 0.7, 0.68)):
    wall = material("wall", color=colour, roughness=0.9)
    floor = material("floor", color=(0.6, 0.55, 0.5), roughness=0.4, texture_scale=12)
    add("plane", (0, 0, 0), (half, half, 1), floor)
    for loc, rot in (((0, half, height / 2), (math.pi / 2, 0, 0)),
                     ((-half, 0, height / 2), (0, math.pi / 2, 0)),
                     ((half, 0, height / 2), (0, math.pi / 2, 0)),
                     ((0, 0, height), (0, 0, 0))):
        ob = add("plane", loc, (half, half if rot[0] == 0 else height / 2, 1), wall)
        ob.rotation_euler = rot


# -- the scenes

@scene("fur", "a furry ball (particle hair, 4000 strands) under a warm key light and a cool "
              "rim light, grey backdrop")
def build_fur():
    add("plane", (0, 0, -1), (6, 6, 1), material("backdrop", color=(0.4, 0.4, 0.42)))
    ball = add("uv_sphere", (0, 0, 0), mat=material("skin", color=(0.5, 0.3, 0.15)), radius=0.8)
    ps = ball.modifiers.new("fur", "PARTICLE_SYSTEM").particle_system.settings
    ps.type, ps.count, ps.hair_length = "HAIR", 4000, 0.35
    # Strand diameter: radius_scale (m) times root_radius/tip_radius: 5 mm to 1 mm.
    ps.radius_scale, ps.root_radius, ps.tip_radius = 0.01, 0.5, 0.1
    ball.data.materials.append(material("fur", color=(0.6, 0.4, 0.2), roughness=0.35))
    ps.material = 2
    light("AREA", (2, -2, 3), 300, size=1.0, color=(1, 0.85, 0.7))
    rim = (math.radians(70), 0, math.radians(-135))
    light("SPOT", (-2, 2, 1.5), 400, size=0.05, rotation=rim, color=(0.6, 0.7, 1))
    world(0.2)
    camera((0, -3.2, 0.6), (0, 0, 0), lens=35)


@scene("motion", "a sphere and a spinning cube crossing the frame fast, motion blur on (shutter "
                 "0.5), checker floor, sun")
def build_motion():
    s = bpy.context.scene
    add("plane", (0, 0, 0), (8, 8, 1), material("floor", color=(0.8, 0.8, 0.8),
                                                texture_scale=16))
    ball = add("uv_sphere", (-1.5, 0, 0.5), mat=material("ball", "metal", (0.9, 0.6, 0.3), 0.2),
               radius=0.5)
    cube = add("cube", (1, 1, 0.5), (0.4, 0.4, 0.4), material("cube", color=(0.2, 0.4, 0.8)))
    s.frame_start = s.frame_end = 1
    for ob, start, end in ((ball, (-2.5, 0, 0.5), (0.5, 0, 0.5)),
                           (cube, (1, 1.5, 0.5), (1, -0.5, 0.5))):
        ob.location = start
        ob.keyframe_insert("location", frame=0)
        ob.location = end
        ob.keyframe_insert("location", frame=2)
    cube.rotation_euler = (0, 0, 0)
    cube.keyframe_insert("rotation_euler", frame=0)
    cube.rotation_euler = (0, 0, math.radians(120))
    cube.keyframe_insert("rotation_euler", frame=2)
    s.render.use_motion_blur = True
    s.render.motion_blur_shutter = 0.5
    light("SUN", (0, 0, 5), 3.0, rotation=(math.radians(40), 0, math.radians(30)))
    world(0.5, (0.4, 0.5, 0.7))
    camera((0, -5, 2), (0, 0, 0.5), lens=40)


@scene("caustics", "a dark room, a glass sphere and a glass slab lit by one tiny hard light: "
                   "caustics on the floor, fireflies everywhere")
def build_caustics():
    room(colour=(0.5, 0.5, 0.5))
    add("uv_sphere", (0.3, 0.2, 0.5), mat=material("glass", "glass", (1, 1, 1), 0.0), radius=0.5)
    add("cube", (-0.8, 0.5, 0.4), (0.3, 0.05, 0.4), material("slab", "glass", (0.9, 1, 0.9), 0.05))
    light("POINT", (0.8, -0.4, 2.2), 150, size=0.01)
    world(0.0)
    camera((0, -1.9, 1.4), (0, 0.4, 0.4), lens=24)


@scene("dof", "eight objects from 1 m to 12 m, focus at 2.5 m, f/0.7 (strong depth of field), "
              "glossy and textured, an emissive strip in the distance")
def build_dof():
    add("plane", (0, 5, 0), (4, 10, 1), material("floor", color=(0.7, 0.7, 0.7), roughness=0.3,
                                                 texture_scale=40))
    for i in range(8):
        kind = ("metal", "diffuse")[i % 2]
        add(("uv_sphere", "cube")[i % 2], ((-1) ** i * 0.5, 1 + i * 1.5, 0.35),
            (0.35, 0.35, 0.35) if i % 2 else (1, 1, 1),
            material("object%d" % i, kind, (0.3 + 0.08 * i, 0.5, 0.8 - 0.08 * i), 0.15),
            **({} if i % 2 else {"radius": 0.35}))
    strip = add("cube", (0, 13, 1.2), (3, 0.05, 0.05), material("strip", "emission",
                                                                (1, 0.9, 0.7), strength=40))
    strip.visible_shadow = False
    light("AREA", (0, -1, 4), 200, size=3)
    world(0.3)
    cam = camera((0, -1.5, 0.6), (0, 4, 0.4), lens=50)
    cam.data.dof.use_dof = True
    cam.data.dof.focus_distance = 2.5
    cam.data.dof.aperture_fstop = 0.7


@scene("volume", "a room filled with thin fog and a bright spot light cutting a beam through "
                 "it, a sphere in the beam")
def build_volume():
    room(colour=(0.4, 0.4, 0.4))
    fog = add("cube", (0, 0, 1.25), (1.99, 1.99, 1.24))
    mat = bpy.data.materials.new("fog")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    vol = nt.nodes.new("ShaderNodeVolumePrincipled")
    vol.inputs["Density"].default_value = 0.08
    nt.links.new(vol.outputs[0], out.inputs["Volume"])
    fog.data.materials.append(mat)
    add("uv_sphere", (0.2, 0.4, 0.6), mat=material("ball", color=(0.8, 0.3, 0.2)), radius=0.4)
    light("SPOT", (-1.5, -1.0, 2.3), 2000, size=0.02,
          rotation=(math.radians(50), 0, math.radians(-55)))
    bpy.context.scene.cycles.volume_bounces = 2
    world(0.0)
    camera((0.5, -1.9, 1.0), (0, 0.5, 0.9), lens=22)


@scene("fence", "a chain-link-like fence of thin wires (1 cm) before a finely textured wall, "
                "late sun: sub-pixel geometry and high-frequency texture")
def build_fence():
    add("plane", (0, 0, 0), (6, 6, 1), material("ground", color=(0.4, 0.35, 0.3),
                                                texture_scale=120))
    wall_material = material("wall", color=(0.8, 0.75, 0.7), texture_scale=200)
    wall = add("plane", (0, 2, 1.5), (3, 1.5, 1), wall_material)
    wall.rotation_euler = (math.pi / 2, 0, 0)
    wire = material("wire", "metal", (0.7, 0.7, 0.7), 0.3)
    for i in range(-20, 21):
        for angle in (math.radians(45), math.radians(-45)):
            ob = add("cylinder", (i * 0.12, 1, 1.2), (0.006, 0.006, 2.2), wire, vertices=8)
            ob.rotation_euler = (0, angle, 0)
    light("SUN", (0, 0, 5), 4.0, rotation=(math.radians(70), 0, math.radians(20)),
          color=(1, 0.8, 0.6))
    world(0.4, (0.4, 0.55, 0.8))
    camera((0.3, -2.5, 1.3), (0, 1.5, 1.2), lens=35)


@scene("dark_interior", "a closed room lit only by sun through one small window: the frame is "
                        "almost all indirect light")
def build_dark_interior():
    room(half=2.0, colour=(0.75, 0.72, 0.65))
    front = add("plane", (0, -2, 1.25), (2, 1.25, 1), material("front", color=(0.75, 0.72, 0.65)))
    front.rotation_euler = (math.pi / 2, 0, 0)
    # The window: a hole cut by a boolean.
    hole = add("cube", (2, 0.5, 1.4), (0.2, 0.35, 0.3))
    wall = next(o for o in bpy.context.scene.objects
                if o.type == "MESH" and tuple(round(v, 3) for v in o.location) == (2.0, 0.0, 1.25))
    wall.modifiers.new("window", "BOOLEAN").object = hole
    hole.hide_render = True
    add("cube", (-0.8, 0.8, 0.4), (0.5, 0.4, 0.4), material("sofa", color=(0.3, 0.15, 0.1)))
    add("uv_sphere", (0.5, -0.4, 0.3), mat=material("vase", "metal", (0.8, 0.7, 0.5), 0.2),
        radius=0.3)
    light("SUN", (5, 0.5, 3), 8.0, rotation=(math.radians(60), 0, math.radians(90)))
    world(0.8, (0.5, 0.6, 0.8))
    camera((-1.7, -1.7, 1.5), (0.8, 0.8, 0.8), lens=18)


# -- rendering

def setup(size):
    s = bpy.context.scene
    r, c = s.render, s.cycles
    r.engine = "CYCLES"
    r.resolution_x = r.resolution_y = size
    r.resolution_percentage = 100
    c.device = "CPU"
    c.use_adaptive_sampling = False
    c.use_animated_seed = False
    c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
    c.max_bounces = 12
    c.caustics_reflective = c.caustics_refractive = True
    s.view_settings.view_transform = "Standard"
    im = r.image_settings
    im.file_format = "OPEN_EXR_MULTILAYER"
    im.color_depth, im.exr_codec, im.color_mode = "32", "ZIP", "RGBA"
    vl = s.view_layers[0]
    vl.name = "ViewLayer"
    vl.cycles.denoising_store_passes = True
    # The second denoiser: a Bilateral Blur of the noisy image into Composite.
    s.use_nodes = True
    r.use_compositing = True
    tree = s.node_tree
    tree.nodes.clear()
    layers = tree.nodes.new("CompositorNodeRLayers")
    blur = tree.nodes.new("CompositorNodeBilateralblur")
    blur.sigma_color, blur.sigma_space, blur.iterations = 0.3, 5.0, 1
    composite = tree.nodes.new("CompositorNodeComposite")
    tree.links.new(layers.outputs["Noisy Image"], blur.inputs["Image"])
    tree.links.new(layers.outputs["Denoising Albedo"], blur.inputs["Determinator"])
    tree.links.new(blur.outputs["Image"], composite.inputs["Image"])


# What setup() and render() write, as the manifests say it: the noisy pass and the passes of
# the two denoisers (benchmarks/trade.py makes one case per denoiser).
NOISY_PASS = "ViewLayer.Noisy Image"
DENOISERS = {
    "oidn": {"pass": "ViewLayer.Combined",
             "what": "Cycles' OpenImageDenoise, albedo + normal, Accurate"},
    "bilateral": {"pass": "Composite.Combined",
                  "what": "Bilateral Blur of the noisy image, albedo as determinator"}}


def rendered_seconds(path):
    """The render times manifest.json `path` kept from an earlier run ({} without one): a
    resumed run keeps the times of the files rendered before."""
    if not os.path.isfile(path):
        return {}
    with open(path) as f:
        return json.load(f).get("render_seconds", {})


def write_manifest(path, manifest):
    """Writes manifest.json `path` whole or not at all."""
    with open(path + ".tmp", "w") as f:
        json.dump(manifest, f, indent=1)
    os.replace(path + ".tmp", path)


def render(path, samples, seed, denoise):
    c = bpy.context.scene.cycles
    c.samples, c.seed = samples, seed
    c.use_denoising = denoise
    c.denoiser, c.denoising_input_passes = "OPENIMAGEDENOISE", "RGB_ALBEDO_NORMAL"
    c.denoising_prefilter = "ACCURATE"
    bpy.context.scene.render.filepath = path
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    if not os.path.isfile(path):
        sys.exit("validation_scenes: the render wrote no %s" % path)
    return round(time.perf_counter() - t0, 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--scenes", nargs="+", default=list(SCENES), choices=list(SCENES))
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--budgets", type=int, nargs="+", default=[32, 128])
    ap.add_argument("--ref-spp", type=int, default=2048)
    args = ap.parse_args()
    for name in args.scenes:
        what, build = SCENES[name]
        folder = os.path.join(args.out, name)
        os.makedirs(folder, exist_ok=True)
        bpy.ops.wm.read_factory_settings(use_empty=True)
        setup(args.size)
        build()
        times = {}
        jobs = [("%s_ref.exr" % name, args.ref_spp, 1000, False)]
        for n in args.budgets:
            jobs += [("%s_%dspp_%s.exr" % (name, n, h), n // 2, seed, True)
                     for h, seed in (("A", 1), ("B", 2))]
        for file, samples, seed, denoise in jobs:
            path = os.path.join(folder, file)
            if not os.path.isfile(path):
                times[file] = render(path, samples, seed, denoise)
                print("%s: %s (%d samples) in %.0f s" % (name, file, samples, times[file]),
                      flush=True)
        # benchmarks/trade.py reads "split", "noisy" and "denoisers" (one case per denoiser).
        path = os.path.join(folder, "manifest.json")
        times = dict(rendered_seconds(path), **times)
        manifest = {"scene": name, "split": "validation", "description": what,
                    "blender_version": bpy.app.version_string, "resolution": [args.size] * 2,
                    "budgets": args.budgets, "ref_spp": args.ref_spp,
                    "noisy": NOISY_PASS, "denoisers": DENOISERS, "render_seconds": times}
        write_manifest(path, manifest)


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)  # bpy 4.5 as a module can hang in its static destructors at exit
