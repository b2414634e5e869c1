#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Does sspc improve an OpenImageDenoise render? OIDN as the denoiser of ../shared/data.

Each seed file's noisy image (ViewLayer.Combined) is denoised as Cycles does with
OpenImageDenoise (its default: the RT filter, HDR, albedo + normal auxiliaries, prefilter
Accurate, i.e. the auxiliaries denoised first and then given as clean; quality High), then
corrected with each preset and training seed; relMSE against <scene>_ref.exr of the noisy image
(yA+yB)/2, the OIDN image (zA+zB)/2 and the corrected one. Features: albedo, normal and the AO
pass as visibility, as in the other studies.

Runs in the project's .venv (pyoidn; Debian's OpenImageIO through its site-packages):

    PYTHONPATH=build/python .venv/bin/python benchmarks/oidn_study.py --data ../shared/data \\
        [--seeds 10] [--presets fast paper auto] [--out benchmarks/oidn_out]

Writes oidn_study.csv and oidn_study.md into --out.
"""
import argparse
import csv
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import trade  # noqa: E402  (the EXR reader and the case finder)

LAYERS = ["ViewLayer.Combined", "ViewLayer.Denoising Albedo", "ViewLayer.Denoising Normal",
          "ViewLayer.AO"]
FIELDS = ["scene", "budget", "preset", "seed", "seconds", "relmse_noisy", "relmse_oidn",
          "relmse_corrected", "rel_to_oidn", "selection"]


def oidn_like_cycles(noisy, albedo, normal):
    """OIDN's RT filter as Cycles runs it by default (prefilter Accurate, HDR, quality High):
    the albedo and normal images denoised on their own first, then given as clean."""
    import pyoidn
    device = pyoidn.Device(pyoidn.OIDN_DEVICE_TYPE_CPU)
    device.commit()

    def run(inputs, out, **flags):
        with pyoidn.Filter(device, pyoidn.OIDN_FILTER_TYPE_RT) as f:
            for name, image in inputs.items():
                f.set_image(name, image, pyoidn.OIDN_FORMAT_FLOAT3)
            f.set_image(pyoidn.OIDN_IMAGE_OUTPUT, out, pyoidn.OIDN_FORMAT_FLOAT3)
            for key, value in flags.items():
                f.set_bool(key, value)
            f.set_quality(pyoidn.OIDN_QUALITY_HIGH)
            f.commit()
            f.execute()
        error = device.get_error()
        if error:
            sys.exit(f"oidn_study: OIDN failed: {error}")

    c = lambda a: np.ascontiguousarray(a, dtype=np.float32)  # noqa: E731
    clean_albedo, clean_normal = np.empty_like(c(albedo)), np.empty_like(c(normal))
    run({pyoidn.OIDN_IMAGE_ALBEDO: c(albedo)}, clean_albedo)
    run({pyoidn.OIDN_IMAGE_NORMAL: c(normal)}, clean_normal)
    out = np.empty_like(c(noisy))
    run({pyoidn.OIDN_IMAGE_COLOR: c(noisy), pyoidn.OIDN_IMAGE_ALBEDO: clean_albedo,
         pyoidn.OIDN_IMAGE_NORMAL: clean_normal}, out, hdr=True, cleanAux=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--presets", nargs="+", default=["fast", "paper", "auto"])
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", default=str(HERE / "oidn_out"))
    args = ap.parse_args()
    import sspc
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cases = [c for c in trade.find_cases(args.data) if c[2] == "-"]  # the seed files
    if not cases:
        sys.exit(f"oidn_study: no <scene>_<N>spp_A.exr/_B.exr + <scene>_ref.exr in {args.data}")
    rows = []
    for scene, budget, _, a_path, b_path, ref_path in cases:
        A, B = trade.load_passes(a_path, LAYERS), trade.load_passes(b_path, LAYERS)
        ref = trade.load_passes(ref_path, ["ViewLayer.Combined"]).get("ViewLayer.Combined")
        if ref is None:
            ref = next(iter(trade.load_passes(ref_path, ["Composite.Combined"]).values()))
        z = [oidn_like_cycles(h["ViewLayer.Combined"], h["ViewLayer.Denoising Albedo"],
                              h["ViewLayer.Denoising Normal"]) for h in (A, B)]
        noisy = 0.5 * (A["ViewLayer.Combined"] + B["ViewLayer.Combined"])
        r_noisy = sspc.metrics.relmse(noisy, ref)
        r_oidn = sspc.metrics.relmse(0.5 * (z[0] + z[1]), ref)
        kw = {}
        for key, layer in (("albedo", "ViewLayer.Denoising Albedo"),
                           ("normal", "ViewLayer.Denoising Normal"),
                           ("visibility", "ViewLayer.AO")):
            kw[key + "_a"], kw[key + "_b"] = A[layer], B[layer]
        for preset in args.presets:
            for seed in range(args.seeds):
                t0 = time.perf_counter()
                image, report = sspc.correct(A["ViewLayer.Combined"], B["ViewLayer.Combined"],
                                             z[0], z[1], preset=preset, seed=seed,
                                             threads=args.threads, **kw)
                r = sspc.metrics.relmse(image, ref)
                row = dict(scene=scene, budget=budget, preset=preset, seed=seed,
                           seconds=round(time.perf_counter() - t0, 3), relmse_noisy=r_noisy,
                           relmse_oidn=r_oidn, relmse_corrected=r, rel_to_oidn=r / r_oidn,
                           selection=report.get("selection", ""))
                rows.append(row)
                print(f"{scene} {budget} {preset} seed {seed}: noisy {r_noisy:.5f} "
                      f"OIDN {r_oidn:.5f} corrected {r:.5f} ({r / r_oidn:.3f}x)", flush=True)
    with open(out / "oidn_study.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    (out / "oidn_study.md").write_text(table(rows, args))
    print(table(rows, args))


def table(rows, args):
    lines = [f"# sspc on OIDN-denoised renders ({platform.processor() or platform.machine()}, "
             f"{args.seeds} seed(s) per preset)", "",
             "relMSE against the reference; corrected: mean ± standard error over the seeds "
             "(× OIDN's).", "",
             "| scene | spp | noisy | OIDN | " + " | ".join(args.presets) + " |",
             "|---|---|---|---|" + "---|" * len(args.presets)]
    cases = sorted({(r["scene"], r["budget"]) for r in rows})
    for scene, budget in cases:
        mine = [r for r in rows if (r["scene"], r["budget"]) == (scene, budget)]
        cells = []
        for preset in args.presets:
            v = [r["relmse_corrected"] for r in mine if r["preset"] == preset]
            mean = sum(v) / len(v)
            se = (math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1) / len(v))
                  if len(v) > 1 else float("nan"))
            cells.append(f"{mean:.5f} ± {se:.5f} ({mean / mine[0]['relmse_oidn']:.3f}×)")
        lines.append(f"| {scene} | {budget.replace('spp', '')} | {mine[0]['relmse_noisy']:.5f} | "
                     f"{mine[0]['relmse_oidn']:.5f} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
