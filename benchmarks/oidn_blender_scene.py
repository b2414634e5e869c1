#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""One scene end to end in official Blender 4.5 (bpy) with Cycles' own OpenImageDenoise.

The example's Cornell-like box (examples/render_example.py) at --size, rendered by the add-on
as an artist would: Render > Sampling > Denoise on (OpenImageDenoise, albedo + normal,
prefilter Accurate, as Blender sets it up), Render Post-Corrected Frame with the preset
auto, the seed files kept. Then each preset and training seed corrects the kept seed files
(sspc.correct_files, the add-on's route) and is measured against a reference rendered
without denoising at --ref-spp. The denoised input is what Cycles wrote (Combined), not
pyoidn's.

    PYTHONPATH=build/python .venv/bin/python benchmarks/oidn_blender_scene.py \\
        --out benchmarks/oidn_blender [--size 256] [--budgets 32 128] [--ref-spp 2048] \\
        [--seeds 10] [--presets fast paper auto]

--seeds 0 only renders (what is not there yet), to correct later.

Writes <out>/oidn_blender_scene.csv and .md (and the renders, which are not committed).
"""

import argparse
import csv
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
os.environ.setdefault("BLENDER_USER_SCRIPTS", tempfile.mkdtemp(prefix="sspc_bench_scripts_"))

import bpy  # noqa: E402

sys.path.insert(0, str(REPO / "examples"))
import render_example  # noqa: E402  (the scene)
sys.path.insert(0, str(HERE))
import trade  # noqa: E402  (the standard error)

ADDON_NAME = "sspc_blender"
FIELDS = ["scene", "budget", "preset", "seed", "seconds", "relmse_noisy", "relmse_oidn",
          "relmse_corrected", "rel_to_oidn", "denoised_share"]


def install_addon(folder):
    import importlib.util

    import addon_utils
    spec = importlib.util.spec_from_file_location("make_zip",
                                                  REPO / "blender_addon" / "make_zip.py")
    make_zip = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_zip)
    os.makedirs(os.path.join(os.environ["BLENDER_USER_SCRIPTS"], "addons"), exist_ok=True)
    path = make_zip.make_zip(os.path.join(folder, ADDON_NAME + ".zip"), ADDON_NAME)
    assert bpy.ops.preferences.addon_install(filepath=path, overwrite=True) == {"FINISHED"}
    addon_utils.modules_refresh()
    if addon_utils.enable(ADDON_NAME, default_set=True) is None:
        sys.exit("oidn_blender_scene: enabling the add-on failed")
    return sys.modules[ADDON_NAME]


def make_scene(args):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    render_example.clear_scene()
    render_example.build_scene(scene)
    render_example.configure_render(scene, argparse.Namespace(size=args.size, threads=0))
    scene.use_nodes = False  # no compositing: Cycles' denoiser is the denoiser
    scene.render.use_compositing = False
    vl = scene.view_layers[0]
    vl.use_pass_ambient_occlusion = False
    return scene


def render_reference(scene, path, spp):
    c = scene.cycles
    saved = c.samples, c.use_denoising, c.seed, scene.render.filepath
    c.samples, c.use_denoising, c.seed = spp, False, 1000
    scene.render.filepath = path
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    print("reference: %d spp in %.0f s" % (spp, time.perf_counter() - t0), flush=True)
    c.samples, c.use_denoising, c.seed, scene.render.filepath = saved


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--budgets", type=int, nargs="+", default=[32, 128])
    ap.add_argument("--ref-spp", type=int, default=2048)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--presets", nargs="+", default=["fast", "paper", "auto"])
    args = ap.parse_args()
    import _cycles
    if not getattr(_cycles, "with_openimagedenoise", False):
        sys.exit("oidn_blender_scene: this bpy %s has no OpenImageDenoise" % bpy.app.version_string)
    import sspc
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    scene = make_scene(args)
    addon = install_addon(str(out))
    ref = str(out / "ref.exr")
    if not os.path.isfile(ref):
        render_reference(scene, ref, args.ref_spp)
    c = scene.cycles
    c.use_denoising, c.denoiser = True, "OPENIMAGEDENOISE"
    c.denoising_input_passes, c.denoising_prefilter = "RGB_ALBEDO_NORMAL", "ACCURATE"
    rows = []
    for budget in args.budgets:
        c.samples = budget
        s = scene.sspc
        s.preset, s.keep_seeds = "AUTO", True
        s.output_path = str(out / ("box_%dspp_" % budget))
        first = out / ("box_%dspp_0001.exr" % budget)
        seeds = [out / ("box_%dspp_0001.seed_%s.exr" % (budget, h)) for h in "AB"]
        if not first.is_file():
            t0 = time.perf_counter()
            assert bpy.ops.sspc.render_frame() == {"FINISHED"}
            print("%d spp: rendered and corrected by the add-on in %.0f s (%s)"
                  % (budget, time.perf_counter() - t0, addon.run_summary.last_summary.route),
                  flush=True)
        for preset in args.presets:
            for seed in range(args.seeds):
                t0 = time.perf_counter()
                r = sspc.correct_files(seeds[0], seeds[1], out / "corrected.exr", preset=preset,
                                       seed=seed, reference=ref)
                layer = r["view_layers"][0]
                m = layer["metrics"]
                row = dict(scene="box (bpy %s)" % bpy.app.version_string, budget=budget,
                           preset=preset, seed=seed, seconds=round(time.perf_counter() - t0, 2),
                           relmse_noisy=m["noisy"]["relmse"], relmse_oidn=m["denoised"]["relmse"],
                           relmse_corrected=m["corrected"]["relmse"],
                           rel_to_oidn=m["corrected"]["relmse"] / m["denoised"]["relmse"],
                           denoised_share=layer["safety_net"]["denoised_share"])
                rows.append(row)
                print("%d spp %s seed %d: noisy %.5f OIDN %.5f corrected %.5f (%.3fx)"
                      % (budget, preset, seed, row["relmse_noisy"], row["relmse_oidn"],
                         row["relmse_corrected"], row["rel_to_oidn"]), flush=True)
    (out / "corrected.exr").unlink(missing_ok=True)
    if not rows:
        print("oidn_blender_scene: rendered into %s; --seeds 0 corrects nothing" % out)
        return
    with open(out / "oidn_blender_scene.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    text = table(rows, args)
    (out / "oidn_blender_scene.md").write_text(text)
    print(text)


def table(rows, args):
    lines = ["# One scene end to end in bpy %s, Cycles' OIDN (%s, %d training seeds)"
             % (bpy.app.version_string, platform.machine(), args.seeds), "",
             "| spp | noisy | OIDN (Cycles) | " + " | ".join(args.presets) + " |",
             "|---|---|---|" + "---|" * len(args.presets)]
    for budget in args.budgets:
        mine = [r for r in rows if r["budget"] == budget]
        cells = []
        for preset in args.presets:
            v = [r["relmse_corrected"] for r in mine if r["preset"] == preset]
            mean, se = sum(v) / len(v), trade.standard_error(v)
            back = sum(r["denoised_share"] for r in mine if r["preset"] == preset) / len(v)
            cells.append("%.5f ± %.5f (%.3f×; %.0f %%)"
                         % (mean, se, mean / mine[0]["relmse_oidn"], 100 * back))
        lines.append("| %d | %.5f | %.5f | " % (budget, mine[0]["relmse_noisy"],
                                                mine[0]["relmse_oidn"]) + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)  # bpy 4.5 as a module can hang in its static destructors at exit
