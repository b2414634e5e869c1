#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The temporal study of issue 18: per-frame seconds, relMSE and temporal relMSE of the
animation that benchmarks/animation_scene.py renders, for the noisy image, Cycles' OIDN, sspc
on each frame independently (paper, auto) and warm-started sspc (each frame from the network
of the frame before), at each budget.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/animation_study.py --data DIR \\
        [--frames 1-24] [--budgets 32 128] [--chunk 8] [--out benchmarks/animation_study]

Errors are measured against the mean of the two reference halves (anim_fFFFF_ref_A/B.exr),
less that reference's own noise: per pixel, (ref_A - ref_B)^2 / 4 estimates the variance of
their mean, and its relMSE term is taken out of every figure (relMSE's own per-pixel weight;
for the temporal figure the variance of the change, the sum of both frames'). What is left
estimates the error against the converged image; the raw figures are in the CSV too.
Temporal relMSE (sspc.metrics.temporal_relmse) is relMSE of the frame-to-frame change,
pixel by pixel, without motion compensation.

Warm-started modes run --frames in order in one sequence; "chunks of N" restarts from
scratch every N frames (what a render farm's tasks of N frames do; at the first budget only).
Every mode runs with `deterministic`, so a frame trained from scratch is the independent
run's (taken from it, not recomputed); the study reruns frames 10-15 of the warm-started
paper sequence from the state saved after frame 9 and says whether the bits are the full
run's.
Writes OUT.csv (one row per budget, mode and frame) and OUT.md (the summary).
"""

import argparse
import csv
import json
import sys
import time
from pathlib import Path

import numpy as np

import sspc

LAYER = "ViewLayer"
FEATURES = {"albedo": LAYER + ".Denoising Albedo", "normal": LAYER + ".Denoising Normal"}


def read_layers(path, layers):
    """{layer: H x W x 3 float32} of the named layers of an EXR."""
    import OpenImageIO as oiio
    buf = oiio.ImageBuf(str(path))
    names = list(buf.spec().channelnames)
    pixels = buf.get_pixels(oiio.FLOAT)
    if pixels is None or pixels.size == 0:
        sys.exit("animation_study: cannot read %s: %s" % (path, buf.geterror()))
    out = {}
    for layer in layers:
        idx = [i for i, n in enumerate(names) if n.rsplit(".", 1)[0] == layer][:3]
        if len(idx) != 3:
            sys.exit("animation_study: %s has no %s (R G B)" % (path, layer))
        out[layer] = np.ascontiguousarray(pixels[:, :, idx])
    return out


class Frame:
    """One frame at one budget: both halves' passes and the reference's halves."""

    def __init__(self, folder, manifest, frame, budget):
        noisy, oidn = manifest["noisy"], manifest["denoisers"]["oidn"]["pass"]
        layers = [noisy, oidn, *FEATURES.values()]
        self.halves = [read_layers(folder / ("anim_f%04d_%dspp_%s.exr" % (frame, budget, h)),
                                   layers) for h in "AB"]
        self.noisy, self.denoised = noisy, oidn
        ra, rb = (read_layers(folder / ("anim_f%04d_ref_%s.exr" % (frame, h)),
                              [LAYER + ".Combined"])[LAYER + ".Combined"] for h in "AB")
        self.ref = 0.5 * (ra + rb)
        self.ref_variance = (ra - rb) ** 2 / 4.0  # of the mean of the two halves

    def image(self, which):
        a, b = self.halves
        layer = self.noisy if which == "noisy" else self.denoised
        return 0.5 * (a[layer] + b[layer])

    def correct(self, **kw):
        a, b = self.halves
        features = {"%s_%s" % (k, h): half[layer] for k, layer in FEATURES.items()
                    for h, half in zip("ab", self.halves)}
        return sspc.correct(a[self.noisy], b[self.noisy], a[self.denoised], b[self.denoised],
                            **features, **kw)


def weight(ref):
    """relMSE's per-sample weight 1 / (mean_rgb(ref)^2 + 0.01) (metrics.cpp), H x W x 1."""
    m = ref.astype(np.float64).mean(axis=-1, keepdims=True)
    return 1.0 / (m * m + 1e-2)


def errors(x, frame, x_prev=None, prev=None):
    """(relMSE, relMSE less the reference's noise, temporal, temporal less its noise)."""
    raw = sspc.metrics.relmse(x, frame.ref)
    noise = float(np.mean(frame.ref_variance * weight(frame.ref)))
    if x_prev is None:
        return raw, raw - noise, "", ""
    temporal = sspc.metrics.temporal_relmse(x, x_prev, frame.ref, prev.ref)
    change_noise = float(np.mean((frame.ref_variance + prev.ref_variance) *
                                 weight(frame.ref - prev.ref)))
    return raw, raw - noise, temporal, temporal - change_noise


def run_mode(frames, numbers, mode, preset, warm, chunk, threads, cold=None):
    """[(image, seconds, report)] of each frame and {frame: state bytes}; warm: each frame
    from the state of the frame before, restarting every `chunk` frames (0: never). A frame
    trained from scratch is the independent run `cold` of the same preset has already made
    (the same bits: deterministic), taken from there when given."""
    out, state, states = [], None, {}
    for i, (number, frame) in enumerate(zip(numbers, frames)):
        if not warm or (chunk and i % chunk == 0) or i == 0:
            state = None
        if state is None and cold is not None:
            out.append(cold[0][i])
            state = sspc.ModelState.from_bytes(cold[1][number])
            states[number] = cold[1][number]
            continue
        t0 = time.perf_counter()
        image, report = frame.correct(preset=preset, warm_start=state, deterministic=True,
                                      threads=threads)
        seconds = time.perf_counter() - t0
        state = report["model_state"]
        states[number] = state.to_bytes()
        out.append((image, seconds, report))
        print("  %-22s frame %3d: %6.2f s%s" % (mode, number, seconds,
                                                " (warm)" if report["warm_start_frames"] else ""),
              flush=True)
    return out, states


def rerun_check(frames, numbers, results, states, preset, threads):
    """Frames 10-15 rerun from the state saved after frame 9: the full run's bits?"""
    if not {9, 10, 15} <= set(numbers):
        return "not run (needs frames 9-15)"
    state = sspc.ModelState.from_bytes(states[9])
    for number in range(10, 16):
        i = numbers.index(number)
        image, report = frames[i].correct(preset=preset, warm_start=state, deterministic=True,
                                          threads=threads)
        if not np.array_equal(image, results[i][0]):
            return "different bits at frame %d" % number
        state = report["model_state"]
    return "the same bits (frames 10-15)"


def frame_range(text):
    first, _, last = text.partition("-")
    return list(range(int(first), int(last or first) + 1))


def cpu_name():
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return "unknown CPU"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, help="animation_scene.py's --out folder")
    ap.add_argument("--frames", type=frame_range, default=frame_range("1-24"))
    ap.add_argument("--budgets", type=int, nargs="+", default=[32, 128])
    ap.add_argument("--chunk", type=int, default=8, help="frames per farm task (0: no run)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=str(Path(__file__).with_name("animation_study")))
    args = ap.parse_args()
    folder = Path(args.data) / "anim"
    manifest = json.loads((folder / "manifest.json").read_text())
    modes = [("paper", "paper", False, 0), ("auto", "auto", False, 0),
             ("paper, warm-started", "paper", True, 0), ("auto, warm-started", "auto", True, 0)]
    if args.chunk:
        modes.append(("paper, warm, chunks of %d" % args.chunk, "paper", True, args.chunk))
    rows, notes = [], []
    target = None
    for budget in args.budgets:
        print("animation_study: %d spp, frames %d-%d"
              % (budget, args.frames[0], args.frames[-1]), flush=True)
        frames = [Frame(folder, manifest, f, budget) for f in args.frames]
        results = {m: [(f.image(m), "", None) for f in frames] for m in ("noisy", "oidn")}
        independent = {}
        for mode, preset, warm, chunk in modes:
            if chunk and budget != args.budgets[0]:
                continue  # the chunks' cost is measured at one budget
            results[mode], states = run_mode(frames, args.frames, mode, preset, warm, chunk,
                                             args.threads, independent.get(preset))
            if not warm:
                independent[preset] = (results[mode], states)
            if mode == "paper, warm-started":
                check = rerun_check(frames, args.frames, results[mode], states, preset,
                                    args.threads)
                notes.append("%d spp: rerun from the saved state: %s" % (budget, check))
            target = target or results[mode][0][2]["simd_target"]
        for mode, per_frame in results.items():
            for i, (image, seconds, report) in enumerate(per_frame):
                prev = (per_frame[i - 1][0], frames[i - 1]) if i else (None, None)
                rel, rel_clean, tem, tem_clean = errors(image, frames[i], *prev)
                share = report["safety_net"]["denoised_share"] if report else ""
                rows.append(dict(budget=budget, mode=mode, frame=args.frames[i],
                                 seconds=seconds, relmse=rel, relmse_clean=rel_clean,
                                 temporal=tem, temporal_clean=tem_clean, denoised_share=share,
                                 warm=report["warm_start_frames"] if report else ""))
    with open(args.out + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    text = summary(rows, args, target, notes)
    Path(args.out + ".md").write_text(text)
    print(text)


def summary(rows, args, target, notes):
    def mean(values):
        values = [v for v in values if v != ""]
        return sum(values) / len(values) if values else float("nan")

    lines = ["# Animation study (benchmarks/animation_study.py)", "",
             "%s, %d threads, combination on %s; frames %d-%d; every mode deterministic. "
             "Errors less the reference's own noise; temporal: mean over frame pairs." %
             (cpu_name(), args.threads, target, args.frames[0], args.frames[-1]), ""]
    for budget in args.budgets:
        rs = [r for r in rows if r["budget"] == budget]
        modes = list(dict.fromkeys(r["mode"] for r in rs))
        paper_s = mean([r["seconds"] for r in rs if r["mode"] == "paper"])
        oidn_t = mean([r["temporal_clean"] for r in rs if r["mode"] == "oidn"])
        lines += ["## %d spp" % budget, "",
                  "| mode | s/frame | paper's s / this | relMSE | temporal relMSE | "
                  "temporal / OIDN's | denoised share |", "|---|---|---|---|---|---|---|"]
        for m in modes:
            mr = [r for r in rs if r["mode"] == m]
            s = mean([r["seconds"] for r in mr])
            t = mean([r["temporal_clean"] for r in mr])
            lines.append("| %s | %s | %s | %.5f | %.5f | %.2f | %s |" % (
                m, "%.2f" % s if s == s else "", "%.1f" % (paper_s / s) if s == s else "",
                mean([r["relmse_clean"] for r in mr]), t, t / oidn_t,
                "%.2f" % mean([r["denoised_share"] for r in mr]) if mr[0]["denoised_share"] != ""
                else ""))
        lines.append("")
    lines += ["- " + n for n in notes]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
