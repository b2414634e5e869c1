# SPDX-License-Identifier: GPL-3.0-or-later
"""Render the small sspc example frame with Blender/Cycles.

Builds a Cornell-like scene procedurally (no .blend file), renders two noisy
seed files (A, B; spp/2 samples each) and a high-spp reference, all as
multilayer EXRs with feature passes and a Bilateral Blur "denoiser" output
in the Composite layer, and writes a manifest.json describing them.

Usage:
    blender -b --factory-startup --python examples/render_example.py -- \
        --out examples/data [--size 128] [--spp 32] [--ref-spp 4096]

Outputs (in --out):
    example_A.exr    seed 1,    spp/2 samples
    example_B.exr    seed 2,    spp/2 samples
    example_ref.exr  seed 1000, ref-spp samples
    manifest.json

Each EXR holds ViewLayer.{Combined, Denoising Albedo, Denoising Normal,
Denoising Depth, AO, Depth, Normal} and Composite.Combined (= bilateral blur
of the noisy ViewLayer.Combined guided by albedo + 0.5 * normal).
"""

import argparse
import json
import math
import os
import sys
import time
import traceback

try:
    import bpy
except ImportError:
    print("ERROR: this script must be run inside Blender, e.g.\n"
          "  blender -b --factory-startup --python examples/render_example.py "
          "-- --out examples/data", file=sys.stderr)
    sys.exit(1)


SCENE_NAME = "example"
SEED_A = 1
SEED_B = 2
SEED_REF = 1000
LAYER = "ViewLayer"

BILATERAL = {"sigma_color": 0.3, "sigma_space": 5.0, "iterations": 1}

DESCRIPTION = (
    "Cornell-like box: diffuse red/green/white walls, procedural checker "
    "texture on the floor, noise-textured diffuse block, rough-glossy metal "
    "sphere (GGX roughness 0.25), lit by one small (0.3 m) area light under "
    "the ceiling; black world.")


class ScriptError(RuntimeError):
    pass


def fail(msg):
    print("ERROR: " + msg, file=sys.stderr, flush=True)
    sys.exit(1)


def parse_args():
    argv = sys.argv
    argv = argv[argv.index("--") + 1:] if "--" in argv else []
    p = argparse.ArgumentParser(
        prog="blender -b --factory-startup --python render_example.py --",
        description="Render the sspc example frame (A, B, reference).")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--size", type=int, default=128, help="square resolution")
    p.add_argument("--spp", type=int, default=32,
                   help="total budget; A and B get spp/2 each")
    p.add_argument("--ref-spp", type=int, default=4096,
                   help="samples of the reference render")
    p.add_argument("--threads", type=int, default=0,
                   help="render threads (0 = all cores)")
    a = p.parse_args(argv)
    if a.size < 8 or a.size > 4096:
        raise ScriptError("--size must be in [8, 4096], got %d" % a.size)
    if a.spp < 2 or a.spp % 2:
        raise ScriptError("--spp must be an even number >= 2, got %d" % a.spp)
    if a.ref_spp < 1:
        raise ScriptError("--ref-spp must be >= 1, got %d" % a.ref_spp)
    if a.ref_spp <= a.spp:
        print("WARNING: --ref-spp (%d) <= --spp (%d); the reference will not "
              "be much better than the seed files" % (a.ref_spp, a.spp),
              flush=True)
    return a


# --------------------------------------------------------------------------
# scene construction
# --------------------------------------------------------------------------

def clear_scene():
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob, do_unlink=True)
    for coll in (bpy.data.meshes, bpy.data.materials, bpy.data.lights,
                 bpy.data.cameras):
        for block in list(coll):
            coll.remove(block)


def new_material(name):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    return mat, nt, out


def diffuse_material(name, color):
    mat, nt, out = new_material(name)
    bsdf = nt.nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (*color, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0
    nt.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return mat


def checker_floor_material():
    mat, nt, out = new_material("floor_checker")
    coord = nt.nodes.new("ShaderNodeTexCoord")
    checker = nt.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 4.0
    checker.inputs["Color1"].default_value = (0.75, 0.75, 0.72, 1.0)
    checker.inputs["Color2"].default_value = (0.22, 0.25, 0.35, 1.0)
    bsdf = nt.nodes.new("ShaderNodeBsdfDiffuse")
    nt.links.new(coord.outputs["Object"], checker.inputs["Vector"])
    nt.links.new(checker.outputs["Color"], bsdf.inputs["Color"])
    nt.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return mat


def noise_block_material():
    mat, nt, out = new_material("block_noise")
    coord = nt.nodes.new("ShaderNodeTexCoord")
    noise = nt.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 6.0
    noise.inputs["Detail"].default_value = 4.0
    noise.inputs["Roughness"].default_value = 0.5
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].position = 0.35
    ramp.color_ramp.elements[0].color = (0.55, 0.45, 0.15, 1.0)
    ramp.color_ramp.elements[1].position = 0.65
    ramp.color_ramp.elements[1].color = (0.85, 0.8, 0.7, 1.0)
    bsdf = nt.nodes.new("ShaderNodeBsdfDiffuse")
    nt.links.new(coord.outputs["Object"], noise.inputs["Vector"])
    nt.links.new(noise.outputs["Fac"], ramp.inputs["Fac"])
    nt.links.new(ramp.outputs["Color"], bsdf.inputs["Color"])
    nt.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return mat


def glossy_sphere_material():
    mat, nt, out = new_material("sphere_glossy")
    bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.distribution = "GGX"
    bsdf.inputs["Base Color"].default_value = (0.9, 0.85, 0.75, 1.0)
    bsdf.inputs["Metallic"].default_value = 1.0
    bsdf.inputs["Roughness"].default_value = 0.25
    nt.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return mat


def add_mesh(name, verts, faces, mat, smooth=False):
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], faces)
    me.validate()
    me.update()
    for poly in me.polygons:
        poly.use_smooth = smooth
    me.materials.append(mat)
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    return ob


def quad(name, corners, mat):
    """corners in counter-clockwise order seen from the side the normal faces."""
    return add_mesh(name, corners, [(0, 1, 2, 3)], mat)


def build_scene(scene):
    white = diffuse_material("wall_white", (0.73, 0.73, 0.73))
    red = diffuse_material("wall_red", (0.63, 0.065, 0.05))
    green = diffuse_material("wall_green", (0.14, 0.45, 0.091))

    # Box x in [-1, 1], y in [-1, 1] (open at y = -1), z in [0, 2].
    # All normals face the inside of the box.
    quad("floor", [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)],
         checker_floor_material())
    quad("ceiling", [(-1, -1, 2), (-1, 1, 2), (1, 1, 2), (1, -1, 2)], white)
    quad("back", [(-1, 1, 0), (1, 1, 0), (1, 1, 2), (-1, 1, 2)], white)
    quad("left", [(-1, -1, 0), (-1, 1, 0), (-1, 1, 2), (-1, -1, 2)], red)
    quad("right", [(1, -1, 0), (1, -1, 2), (1, 1, 2), (1, 1, 0)], green)

    # Tall noise-textured block, rotated about z.
    hx, hy, hz = 0.3, 0.3, 0.6
    verts = [(sx * hx, sy * hy, sz * hz + hz)
             for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4),
             (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    block = add_mesh("block", verts, faces, noise_block_material())
    block.location = (-0.42, 0.35, 0.0)
    block.rotation_euler = (0.0, 0.0, math.radians(20.0))

    # Glossy sphere.
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32,
                                         radius=0.38,
                                         location=(0.45, -0.15, 0.38))
    sphere = bpy.context.active_object
    sphere.name = "sphere"
    for poly in sphere.data.polygons:
        poly.use_smooth = True
    sphere.data.materials.append(glossy_sphere_material())

    # One small area light just below the ceiling, pointing down.
    light = bpy.data.lights.new("area_light", type="AREA")
    light.shape = "SQUARE"
    light.size = 0.3
    light.energy = 40.0
    light.color = (1.0, 0.93, 0.82)
    light_ob = bpy.data.objects.new("area_light", light)
    light_ob.location = (0.0, 0.0, 1.99)
    light_ob.visible_camera = True      # the emitter shows up in the frame
    scene.collection.objects.link(light_ob)

    # Fixed camera looking into the box through the open side.
    cam = bpy.data.cameras.new("camera")
    cam.sensor_fit = "HORIZONTAL"
    cam.angle = math.radians(40.0)
    cam.clip_start = 0.1
    cam.clip_end = 100.0
    cam_ob = bpy.data.objects.new("camera", cam)
    cam_ob.location = (0.0, -3.4, 1.0)
    cam_ob.rotation_euler = (math.radians(90.0), 0.0, 0.0)
    scene.collection.objects.link(cam_ob)
    scene.camera = cam_ob

    # Black world (no environment light); AO pass distance.
    world = scene.world or bpy.data.worlds.new("World")
    scene.world = world
    world.use_nodes = True
    bg = world.node_tree.nodes.get("Background")
    if bg is not None:
        bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
        bg.inputs["Strength"].default_value = 0.0
    world.color = (0.0, 0.0, 0.0)
    world.light_settings.distance = 0.5


# --------------------------------------------------------------------------
# render settings, passes, compositor
# --------------------------------------------------------------------------

def configure_render(scene, args):
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x = args.size
    r.resolution_y = args.size
    r.resolution_percentage = 100
    r.pixel_aspect_x = 1.0
    r.pixel_aspect_y = 1.0
    r.use_border = False
    r.use_motion_blur = False
    r.film_transparent = False
    r.use_compositing = True
    r.use_sequencer = False
    r.use_persistent_data = False
    if args.threads > 0:
        r.threads_mode = "FIXED"
        r.threads = args.threads
    else:
        r.threads_mode = "AUTO"
    scene.frame_set(1)

    c = scene.cycles
    c.device = "CPU"
    c.use_animated_seed = False
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.use_preview_denoising = False
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.blur_glossy = 0.0          # "Filter Glossy"
    patterns = {e.identifier for e in
                c.bl_rna.properties["sampling_pattern"].enum_items}
    # Blender 4.2+ offers automatic, tabulated Sobol and blue noise only.
    c.sampling_pattern = ("PROGRESSIVE_MULTI_JITTER"
                          if "PROGRESSIVE_MULTI_JITTER" in patterns else "AUTOMATIC")
    c.pixel_filter_type = "BLACKMAN_HARRIS"
    c.filter_width = 1.5
    c.max_bounces = 12
    c.diffuse_bounces = 6
    c.glossy_bounces = 6
    c.transmission_bounces = 12
    c.volume_bounces = 0
    c.transparent_max_bounces = 8
    c.caustics_reflective = True
    c.caustics_refractive = True
    c.time_limit = 0.0
    if hasattr(c, "use_light_tree"):
        c.use_light_tree = False

    vs = scene.view_settings
    vs.view_transform = "Standard"
    vs.look = "None"
    vs.exposure = 0.0
    vs.gamma = 1.0
    scene.display_settings.display_device = "sRGB"
    colorspaces = {e.identifier for e in scene.sequencer_colorspace_settings.bl_rna
                   .properties["name"].enum_items}
    # Blender 4.0 renamed it.
    scene.sequencer_colorspace_settings.name = ("Linear" if "Linear" in colorspaces
                                                else "Linear Rec.709")

    im = r.image_settings
    im.file_format = "OPEN_EXR_MULTILAYER"
    im.color_depth = "32"
    im.exr_codec = "ZIP"
    im.color_mode = "RGBA"
    r.use_file_extension = True

    # Single view layer named ViewLayer with the passes we need.
    vl = scene.view_layers[0]
    vl.name = LAYER
    while len(scene.view_layers) > 1:
        scene.view_layers.remove(scene.view_layers[-1])
    vl.use = True
    vl.use_pass_combined = True
    vl.use_pass_z = True
    vl.use_pass_normal = True
    vl.use_pass_ambient_occlusion = True
    vl.cycles.denoising_store_passes = True   # Denoising Albedo/Normal/Depth
    return vl


def build_compositor(scene):
    scene.use_nodes = True
    nt = scene.node_tree
    nt.nodes.clear()
    nt.execution_mode = "TILED"

    rl = nt.nodes.new("CompositorNodeRLayers")
    rl.scene = scene
    rl.layer = LAYER
    rl.location = (-600, 0)

    # Force the render-layer node to refresh its sockets for the passes.
    scene.view_layers.update()
    needed = ("Image", "Denoising Albedo", "Denoising Normal")
    missing = [s for s in needed if s not in rl.outputs]
    if missing:
        raise ScriptError("Render Layers node lacks outputs %s (have: %s)"
                          % (missing, [o.name for o in rl.outputs]))

    mix = nt.nodes.new("CompositorNodeMixRGB")
    mix.blend_type = "ADD"
    mix.use_clamp = False
    mix.use_alpha = False
    mix.inputs["Fac"].default_value = 0.5   # result = albedo + 0.5 * normal
    mix.location = (-300, -200)
    nt.links.new(rl.outputs["Denoising Albedo"], mix.inputs[1])
    nt.links.new(rl.outputs["Denoising Normal"], mix.inputs[2])

    bil = nt.nodes.new("CompositorNodeBilateralblur")
    bil.iterations = BILATERAL["iterations"]
    bil.sigma_color = BILATERAL["sigma_color"]
    bil.sigma_space = BILATERAL["sigma_space"]
    bil.location = (0, 0)
    nt.links.new(rl.outputs["Image"], bil.inputs["Image"])
    nt.links.new(mix.outputs["Image"], bil.inputs["Determinator"])

    comp = nt.nodes.new("CompositorNodeComposite")
    comp.use_alpha = True
    comp.location = (300, 0)
    nt.links.new(bil.outputs["Image"], comp.inputs["Image"])
    return rl


# --------------------------------------------------------------------------
# rendering
# --------------------------------------------------------------------------

def render_to(scene, path, spp, seed):
    scene.cycles.samples = spp
    scene.cycles.seed = seed
    scene.render.filepath = path
    if os.path.exists(path):
        os.remove(path)
    print("Rendering %s (spp %d, seed %d) ..." % (os.path.basename(path),
                                                  spp, seed), flush=True)
    t0, c0 = time.perf_counter(), time.process_time()
    res = bpy.ops.render.render(write_still=True)
    t1, c1 = time.perf_counter(), time.process_time()
    if "FINISHED" not in res:
        raise ScriptError("render of %s returned %s" % (path, res))
    if not os.path.isfile(path) or os.path.getsize(path) == 0:
        # Blender may have appended a frame number / extension.
        raise ScriptError("render finished but %s was not written "
                          "(check scene.render.filepath handling)" % path)
    dt, dc = t1 - t0, c1 - c0
    print("  done in %.2f s wall, %.2f s CPU, %d bytes"
          % (dt, dc, os.path.getsize(path)), flush=True)
    return round(dt, 3), round(dc, 2)


def settings_dict(scene, args):
    c = scene.cycles
    r = scene.render
    return {
        "engine": r.engine,
        "device": c.device,
        "use_animated_seed": bool(c.use_animated_seed),
        "adaptive_sampling": bool(c.use_adaptive_sampling),
        "denoising": bool(c.use_denoising),
        "sample_clamp_direct": c.sample_clamp_direct,
        "sample_clamp_indirect": c.sample_clamp_indirect,
        "filter_glossy": c.blur_glossy,
        "sampling_pattern": c.sampling_pattern,
        "pixel_filter": c.pixel_filter_type,
        "filter_width": c.filter_width,
        "max_bounces": c.max_bounces,
        "diffuse_bounces": c.diffuse_bounces,
        "glossy_bounces": c.glossy_bounces,
        "transmission_bounces": c.transmission_bounces,
        "volume_bounces": c.volume_bounces,
        "transparent_bounces": c.transparent_max_bounces,
        "caustics_reflective": bool(c.caustics_reflective),
        "caustics_refractive": bool(c.caustics_refractive),
        "motion_blur": bool(r.use_motion_blur),
        "frame": scene.frame_current,
        "ao_distance": round(scene.world.light_settings.distance, 6),
        "resolution": [r.resolution_x, r.resolution_y],
        "threads": r.threads,
        "view_transform": scene.view_settings.view_transform,
        "exr": {
            "format": r.image_settings.file_format,
            "depth": r.image_settings.color_depth,
            "codec": r.image_settings.exr_codec,
        },
    }


CHANNELS = {
    "ViewLayer.Combined": ["R", "G", "B", "A"],
    "ViewLayer.Denoising Albedo": ["R", "G", "B"],
    "ViewLayer.Denoising Normal": ["X", "Y", "Z"],
    "ViewLayer.Denoising Depth": ["Z"],
    "ViewLayer.AO": ["R", "G", "B"],
    "ViewLayer.Depth": ["Z"],
    "ViewLayer.Normal": ["X", "Y", "Z"],
    "Composite.Combined": ["R", "G", "B", "A"],
}


def main():
    args = parse_args()
    out_dir = os.path.abspath(args.out)
    os.makedirs(out_dir, exist_ok=True)
    if not os.access(out_dir, os.W_OK):
        raise ScriptError("output directory %s is not writable" % out_dir)

    scene = bpy.context.scene
    clear_scene()
    build_scene(scene)
    configure_render(scene, args)
    build_compositor(scene)

    half = args.spp // 2
    jobs = [
        ("example_A.exr", "seed A", half, SEED_A),
        ("example_B.exr", "seed B", half, SEED_B),
        ("example_ref.exr", "reference", args.ref_spp, SEED_REF),
    ]
    files = {}
    for name, role, spp, seed in jobs:
        path = os.path.join(out_dir, name)
        wall, cpu = render_to(scene, path, spp, seed)
        files[name] = {
            "role": role,
            "spp": spp,
            "seeds": [seed],
            "render_time_s": wall,
            "render_cpu_s": cpu,
            "bytes": os.path.getsize(path),
            "layers": [LAYER, "Composite"],
        }
        if role != "reference":
            files[name]["budget_spp"] = args.spp

    manifest = {
        "scene": SCENE_NAME,
        "split": "example",
        "description": DESCRIPTION,
        "generator": "examples/render_example.py",
        "command": ("blender -b --factory-startup --python "
                    "examples/render_example.py -- --out %s --size %d "
                    "--spp %d --ref-spp %d"
                    % (args.out, args.size, args.spp, args.ref_spp)),
        "resolution": [args.size, args.size],
        "blender_version": bpy.app.version_string,
        "render_settings": settings_dict(scene, args),
        "budgets": {
            str(args.spp): {
                "seed_file_spp": half,
                "seeds": {"A": SEED_A, "B": SEED_B},
            }
        },
        "naming": "example_{A,B}.exr: seed files with budget/2 spp each "
                  "(seeds 1 and 2); A + B together use the full budget. "
                  "example_ref.exr: reference (seed 1000). "
                  "Composite.Combined = bilateral denoiser output of that "
                  "file's noisy ViewLayer.Combined.",
        "channels": CHANNELS,
        "passes": ["Combined", "Depth", "Normal", "AO", "Denoising Albedo",
                   "Denoising Normal", "Denoising Depth"],
        "notes": [
            "ViewLayer.Depth.Z is written from the first sample only; "
            "background: Depth.Z = 1e10, Denoising Depth = 0, normals = 0 "
            "(the camera sees only the inside of the box).",
            "Features (albedo, normals, AO, Denoising Depth) are averaged "
            "over the pixel's samples; Denoising Albedo/Normal follow "
            "specular paths on the glossy sphere.",
            "The area light is visible to the camera (~78 px at 128^2, "
            "radiance ~110); Cycles writes the emission into "
            "Denoising Albedo there (values ~50-100, not in [0, 1]).",
        ],
        "storage": "float32 for all channels, ZIP compression",
        "reference": {
            "file": "example_ref.exr",
            "spp": args.ref_spp,
            "seed": SEED_REF,
            "render_time_s": files["example_ref.exr"]["render_time_s"],
            "render_cpu_s": files["example_ref.exr"]["render_cpu_s"],
        },
        "denoiser": {
            "name": "Blender compositor Bilateral Blur "
                    "(CompositorNodeBilateralblur)",
            "blender_version": bpy.app.version_string,
            "image": "ViewLayer.Combined (noisy RGBA)",
            "determinator": "Denoising Albedo + 0.5 * Denoising Normal "
                            "(Mix node, blend ADD, fac 0.5, no clamp)",
            "sigma_color": BILATERAL["sigma_color"],
            "sigma_space": BILATERAL["sigma_space"],
            "iterations": BILATERAL["iterations"],
            "execution_mode": scene.node_tree.execution_mode,
            "output_layer": "Composite.Combined.R/G/B/A",
        },
        "files": files,
    }
    mpath = os.path.join(out_dir, "manifest.json")
    with open(mpath, "w") as f:
        json.dump(manifest, f, indent=1)
        f.write("\n")
    print("Wrote %s" % mpath, flush=True)


if __name__ == "__main__":
    try:
        main()
    except SystemExit:
        raise
    except ScriptError as e:
        fail(str(e))
    except Exception:
        traceback.print_exc()
        fail("unexpected exception (see traceback above)")
    sys.exit(0)
