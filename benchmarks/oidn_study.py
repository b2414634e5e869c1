#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Does sspc improve an OpenImageDenoise render? OIDN as the denoiser of ../shared/data.

Each seed file's noisy image (ViewLayer.Combined) is denoised as Cycles does with
OpenImageDenoise (sspc.oidn.denoise: the RT filter, HDR, albedo + normal auxiliaries,
prefilter Accurate, i.e. the auxiliaries denoised first and then given as clean; quality
High), then
corrected with each preset and training seed; relMSE against <scene>_ref.exr of the noisy image
(yA+yB)/2, the OIDN image (zA+zB)/2 and the corrected one. Features: albedo, normal and the AO
pass as visibility, as in the other studies.

Runs in the project's .venv (pyoidn; Debian's OpenImageIO through its site-packages):

    PYTHONPATH=build/python .venv/bin/python benchmarks/oidn_study.py --data ../shared/data \\
        [--seeds 10] [--presets fast paper auto] [--out benchmarks/oidn_out]

Writes oidn_study.csv (row by row; a rerun skips the runs it holds) and oidn_study.md into
--out.
"""
import argparse
import csv
import os
import sys
import time
from pathlib import Path


HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import trade  # noqa: E402  (the EXR reader and the case finder)

LAYERS = ["ViewLayer.Combined", "ViewLayer.Denoising Albedo", "ViewLayer.Denoising Normal",
          "ViewLayer.AO"]
FIELDS = ["scene", "budget", "preset", "seed", "seconds", "relmse_noisy", "relmse_oidn",
          "relmse_corrected", "rel_to_oidn", "denoised_share", "selection", "simd_target"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--presets", nargs="+", default=["fast", "paper", "auto"])
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", default=str(HERE / "oidn_out"))
    args = ap.parse_args()
    import sspc
    import sspc.oidn
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cases = [c for c in trade.find_cases(args.data) if c[2] == "-"]  # the seed files
    if not cases:
        sys.exit(f"oidn_study: no <scene>_<N>spp_A.exr/_B.exr + <scene>_ref.exr in {args.data}")
    # Rows are appended to the CSV as they come, and a rerun goes on where one stopped: the
    # full study takes most of an hour on 2 cores.
    csv_path = out / "oidn_study.csv"
    rows = []
    if csv_path.is_file():
        with open(csv_path, newline="") as f:
            rows = [dict(r, relmse_noisy=float(r["relmse_noisy"]),
                         relmse_oidn=float(r["relmse_oidn"]),
                         relmse_corrected=float(r["relmse_corrected"]),
                         denoised_share=float(r["denoised_share"])) for r in csv.DictReader(f)]
    done = {(r["scene"], r["budget"], r["preset"], str(r["seed"])) for r in rows}
    # Rewritten with today's columns (a column added since reads as empty), then appended to.
    with open(csv_path.with_suffix(".tmp"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS, restval="", extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    os.replace(csv_path.with_suffix(".tmp"), csv_path)
    csv_file = open(csv_path, "a", newline="")
    writer = csv.DictWriter(csv_file, fieldnames=FIELDS)
    for scene, budget, _, a_path, b_path, ref_path in cases:
        if all((scene, budget, p, str(s)) in done for p in args.presets for s in range(args.seeds)):
            continue  # nothing left to run: do not denoise it again
        A, B = trade.load_passes(a_path, LAYERS), trade.load_passes(b_path, LAYERS)
        ref = trade.load_passes(ref_path, ["ViewLayer.Combined"]).get("ViewLayer.Combined")
        if ref is None:
            ref = next(iter(trade.load_passes(ref_path, ["Composite.Combined"]).values()))
        z = [sspc.oidn.denoise(h["ViewLayer.Combined"], h["ViewLayer.Denoising Albedo"],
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
                if (scene, budget, preset, str(seed)) in done:
                    continue
                t0 = time.perf_counter()
                image, report = sspc.correct(A["ViewLayer.Combined"], B["ViewLayer.Combined"],
                                             z[0], z[1], preset=preset, seed=seed,
                                             threads=args.threads, **kw)
                r = sspc.metrics.relmse(image, ref)
                row = dict(scene=scene, budget=budget, preset=preset, seed=seed,
                           seconds=round(time.perf_counter() - t0, 3), relmse_noisy=r_noisy,
                           relmse_oidn=r_oidn, relmse_corrected=r, rel_to_oidn=r / r_oidn,
                           denoised_share=report["safety_net"]["denoised_share"],
                           selection=report.get("selection", ""),
                           simd_target=report["simd_target"])
                rows.append(row)
                writer.writerow(row)
                csv_file.flush()
                print(f"{scene} {budget} {preset} seed {seed}: noisy {r_noisy:.5f} "
                      f"OIDN {r_oidn:.5f} corrected {r:.5f} ({r / r_oidn:.3f}x)", flush=True)
    csv_file.close()
    rows = [r for r in rows if r["preset"] in args.presets and int(r["seed"]) < args.seeds]
    (out / "oidn_study.md").write_text(table(rows, args))
    print(table(rows, args))


def table(rows, args):
    targets = " ".join(sorted({r.get("simd_target") or "?" for r in rows}))
    lines = [f"# sspc on OIDN-denoised renders ({trade.cpu_name()}, {os.cpu_count()} cores, "
             f"Highway target {targets}; {args.seeds} seed(s) per preset)", "",
             "relMSE against the reference; corrected: mean ± standard error over the seeds "
             "(× OIDN's; the share of the output the safety net gave back to OIDN's image; "
             "mean wall seconds of sspc.correct).",
             "",
             "| scene | spp | noisy | OIDN | " + " | ".join(args.presets) + " |",
             "|---|---|---|---|" + "---|" * len(args.presets)]
    cases = sorted({(r["scene"], r["budget"]) for r in rows})
    for scene, budget in cases:
        mine = [r for r in rows if (r["scene"], r["budget"]) == (scene, budget)]
        cells = []
        for preset in args.presets:
            v = [r["relmse_corrected"] for r in mine if r["preset"] == preset]
            mean, se = sum(v) / len(v), trade.standard_error(v)
            back = sum(r["denoised_share"] for r in mine if r["preset"] == preset) / len(v)
            secs = sum(float(r["seconds"]) for r in mine if r["preset"] == preset) / len(v)
            cells.append(f"{mean:.5f} ± {se:.5f} ({mean / mine[0]['relmse_oidn']:.3f}×; "
                         f"{100 * back:.0f} %; {secs:.1f} s)")
        lines.append(f"| {scene} | {budget.replace('spp', '')} | {mine[0]['relmse_noisy']:.5f} | "
                     f"{mine[0]['relmse_oidn']:.5f} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
