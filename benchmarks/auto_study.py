#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The `auto` preset against `paper` and the denoised input, and the reference-free error
estimate against the truth (issue 8).

For every scene, budget and denoiser of a data folder (default: the repo's example frame;
--data ../shared/data for all 16 cases) runs each preset, in this process, and records wall
and CPU seconds, relMSE against the reference of the output (and of the denoised and noisy
inputs), and, per half, the estimated relMSE of the report beside the true relMSE of the same
half images (noisy y_h, denoised z_h, the corrected halves g_h returned by halves=True).

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/auto_study.py --data ../shared/data

Writes auto_study.md and auto_study.csv into --out.
"""
import argparse
import csv
import importlib.machinery
import resource
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
trade = importlib.machinery.SourceFileLoader("trade", str(HERE / "trade.py")).load_module()
LAYERS = ["Composite.Combined", "ViewLayer.Combined", "ViewLayer.Denoising Albedo",
          "ViewLayer.Denoising Normal", "ViewLayer.AO"]


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def run_case(case, preset, seed, threads):
    import sspc
    rel = sspc.metrics.relmse
    scene, budget, den, a, b, ref = case
    A, B = trade.load_passes(a, LAYERS), trade.load_passes(b, LAYERS)
    ref = trade.load_passes(ref, ["ViewLayer.Combined"])["ViewLayer.Combined"]
    kw = {k + "_a": A[l] for k, l in (("albedo", LAYERS[2]), ("normal", LAYERS[3]),
                                      ("visibility", LAYERS[4])) if l in A}
    kw.update({k + "_b": B[l] for k, l in (("albedo", LAYERS[2]), ("normal", LAYERS[3]),
                                           ("visibility", LAYERS[4])) if l in B})
    ya, yb = A["ViewLayer.Combined"], B["ViewLayer.Combined"]
    za, zb = A["Composite.Combined"], B["Composite.Combined"]
    t0, c0 = time.perf_counter(), cpu_seconds()
    image, report, (ga, gb) = sspc.correct(ya, yb, za, zb, preset=preset, seed=seed,
                                           threads=threads, halves=True, **kw)
    seconds, cpu = time.perf_counter() - t0, cpu_seconds() - c0
    pos = lambda x: np.maximum(x, 0)  # the engine clamps colours to >= 0
    half_true = lambda xa, xb: 0.5 * (rel(pos(xa), ref) + rel(pos(xb), ref))
    e = report["estimates"]
    chosen = [c for c in report["candidates"] if c["verdict"] == "chosen"]
    return {
        "scene": scene, "budget": budget, "denoiser": den, "preset": preset, "seed": seed,
        "seconds": seconds, "cpu_seconds": cpu,
        "relmse_noisy": rel(0.5 * (pos(ya) + pos(yb)), ref),
        "relmse_denoised": rel(0.5 * (pos(za) + pos(zb)), ref),
        "relmse_output": rel(image, ref),
        "true_half_noisy": half_true(ya, yb), "true_half_denoised": half_true(za, zb),
        "true_half_output": half_true(ga, gb),
        "est_noisy": e["noisy"], "est_denoised": e["denoised"], "est_corrected": e["corrected"],
        "est_output": e["output"], "held_out": e["held_out"],
        "safety_weight": 1.0 - report["safety_net"]["denoised_share"],
        "chosen": chosen[0]["model"] if chosen else "",
        # auto's last step: the chosen model refitted on every tile, or (when the refit did
        # worse on the held-out tiles than the held-out network) the held-out networks
        "output_from": ("refit" if "refitted on every tile" in report["selection"] else
                        "held-out networks" if chosen else ""),
    }


def ranking(values):
    return sorted(range(len(values)), key=lambda i: values[i])


def write(rows, out, args):
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "auto_study.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    key = lambda r: (r["scene"], r["budget"], r["denoiser"])
    cases = sorted({key(r) for r in rows})
    mean = lambda xs: sum(xs) / len(xs) if xs else float("nan")
    by = lambda c, p: [r for r in rows if key(r) == c and r["preset"] == p]
    with open(out / "auto_study.md", "w") as f:
        f.write(f"# auto vs paper ({', '.join(args.presets)}; seeds {args.seeds}; "
                f"threads {args.threads}; load average at start {args.load})\n\n")
        f.write("relMSE of the output against the reference (mean over seeds); ratio to the "
                "denoised input in brackets; seconds wall / CPU.\n\n")
        f.write("| scene | spp | denoiser | denoised | " +
                " | ".join(f"{p} | {p} s" for p in args.presets) + " | auto model |\n")
        f.write("|---|---|---|---|" + "---|---|" * len(args.presets) + "---|\n")
        for c in cases:
            d = by(c, args.presets[0])[0]["relmse_denoised"]
            cells = []
            for p in args.presets:
                rs = by(c, p)
                v = mean([r["relmse_output"] for r in rs])
                cells.append(f"{v:.5f} ({v / d:.3f})")
                cells.append(f"{mean([r['seconds'] for r in rs]):.1f} / "
                             f"{mean([r['cpu_seconds'] for r in rs]):.1f}")
            models = sorted({r["chosen"] + ("" if r["output_from"] == "refit" else
                                            " (held-out networks)") for r in by(c, "auto")})
            f.write(f"| {c[0]} | {c[1]} | {c[2]} | {d:.5f} | " + " | ".join(cells) +
                    f" | {'; '.join(models)} |\n")
        if "auto" in args.presets and "paper" in args.presets:
            auto = {c: mean([r["relmse_output"] for r in by(c, "auto")]) for c in cases}
            paper = {c: mean([r["relmse_output"] for r in by(c, "paper")]) for c in cases}
            den = {c: by(c, "auto")[0]["relmse_denoised"] for c in cases}
            f.write(f"\nauto at or below paper: {sum(auto[c] <= paper[c] for c in cases)} of "
                    f"{len(cases)}; auto at or below the denoised input: "
                    f"{sum(auto[c] <= den[c] for c in cases)} of {len(cases)}; mean seconds "
                    f"auto {mean([r['seconds'] for r in rows if r['preset'] == 'auto']):.2f} "
                    f"(CPU {mean([r['cpu_seconds'] for r in rows if r['preset'] == 'auto']):.1f})"
                    f", paper {mean([r['seconds'] for r in rows if r['preset'] == 'paper']):.2f}"
                    f" (CPU {mean([r['cpu_seconds'] for r in rows if r['preset'] == 'paper']):.1f}"
                    f"); mean relMSE ratio auto/paper "
                    f"{mean([auto[c] / paper[c] for c in cases]):.3f}.\n")
        f.write("\n## The estimate against the truth, per half (the first preset's runs)\n\n"
                "Estimated (report) and true (against the reference) relMSE of the half "
                "images: noisy y_h, denoised z_h and the output halves. Ranking: whether the "
                "estimates order the three as the truth does.\n\n")
        f.write("| scene | spp | denoiser | noisy est / true | denoised est / true | "
                "output est / true | held out | ranking |\n|---|---|---|---|---|---|---|---|\n")
        agree = 0
        for c in cases:
            r = by(c, args.presets[0])[0]
            est = [r["est_noisy"], r["est_denoised"], r["est_output"]]
            tru = [r["true_half_noisy"], r["true_half_denoised"], r["true_half_output"]]
            same = ranking(est) == ranking(tru)
            agree += same
            f.write(f"| {c[0]} | {c[1]} | {c[2]} | " + " | ".join(
                f"{e:.4f} / {t:.4f}" for e, t in zip(est, tru)) +
                f" | {'yes' if r['held_out'] else 'no'} | {'same' if same else 'differs'} |\n")
        f.write(f"\nRankings agree on {agree} of {len(cases)} cases.\n")
    print((out / "auto_study.md").read_text())


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--data", default=str(HERE.parent / "examples" / "data"))
    p.add_argument("--presets", nargs="+", default=["auto", "paper"])
    p.add_argument("--seeds", nargs="+", type=int, default=[0])
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--only", default="", help="run only cases whose name contains this")
    p.add_argument("--out", default=str(HERE / "auto_out"))
    args = p.parse_args()
    args.load = open("/proc/loadavg").read().split()[0]
    rows = []
    for case in trade.find_cases(args.data):
        if args.only not in "_".join(case[:3]):
            continue
        for preset in args.presets:
            for seed in args.seeds:
                rows.append(run_case(case, preset, seed, args.threads))
                r = rows[-1]
                print(f"{'_'.join(case[:3])} {preset} seed {seed}: relMSE {r['relmse_output']:.5f}"
                      f" (denoised {r['relmse_denoised']:.5f}) {r['seconds']:.1f} s", flush=True)
    write(rows, Path(args.out), args)


if __name__ == "__main__":
    main()
