#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The temporal study of issue 18: per-frame seconds, relMSE and temporal relMSE of the
animation that benchmarks/animation_scene.py renders, for the noisy image, Cycles' OIDN, sspc
on each frame independently (paper, auto) and warm-started sspc (each frame from the network
of the frame before), at each budget.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/animation_study.py --data DIR \\
        [--frames 1-24] [--budgets 32 128] [--chunk 8] [--out benchmarks/animation_study]
        [--modes MODE ...] [--save-images DIR]

Errors are measured against the mean of the two reference halves (anim_fFFFF_ref_A/B.exr),
less that reference's own noise: per pixel, (ref_A - ref_B)^2 / 4 estimates the variance of
their mean, and its relMSE term is taken out of every figure (relMSE's own per-pixel weight;
for the temporal figure the variance of the change, the sum of both frames'). What is left
estimates the error against the converged image; the raw figures are in the CSV too.
Temporal relMSE (sspc.metrics.temporal_relmse) is relMSE of the frame-to-frame change,
pixel by pixel, without motion compensation.

Warm-started modes run --frames in order in one sequence, without the temporal history
("warm-started": temporal_history off) or with it ("warm + history": each tile blended towards
the previous frame's output moved along the Vector pass where the estimate says so; depth and
the Vector pass are given to every mode, neither is a network input); "chunks of N" restarts
from scratch every N frames (what a render farm's tasks of N frames do; at the first budget
only). Since the reference's noise term is the same for every mode at a budget, "temporal less
OIDN's" is the difference the noise leaves alone (a ratio would not be: at 128 spp the
reference's noise is most of the raw figure).
Every mode runs with `deterministic`, so a frame trained from scratch is the independent
run's (taken from it, not recomputed); the study reruns frames 10-15 of the warm-started
sequences with the history from the state saved after frame 9 and says whether the bits are
the full run's. --modes runs some modes only (the ratio to paper's seconds needs "paper").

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
DEPTH = LAYER + ".Denoising Depth"  # for the temporal history (not a network input)


def read_layers(path, layers, channels=3):
    """{layer: H x W x channels float32} of the named layers of an EXR."""
    import OpenImageIO as oiio
    buf = oiio.ImageBuf(str(path))
    names = list(buf.spec().channelnames)
    pixels = buf.get_pixels(oiio.FLOAT)
    if pixels is None or pixels.size == 0:
        sys.exit("animation_study: cannot read %s: %s" % (path, buf.geterror()))
    out = {}
    for layer in layers:
        idx = [i for i, n in enumerate(names) if n.rsplit(".", 1)[0] == layer][:channels]
        if len(idx) != channels:
            sys.exit("animation_study: %s has no %s (%d channels)" % (path, layer, channels))
        out[layer] = np.ascontiguousarray(pixels[:, :, idx])
    return out


class Frame:
    """One frame at one budget: both halves' passes and the reference's halves."""

    def __init__(self, folder, manifest, frame, budget):
        noisy, oidn = manifest["noisy"], manifest["denoisers"]["oidn"]["pass"]
        layers = [noisy, oidn, *FEATURES.values()]
        files = [folder / ("anim_f%04d_%dspp_%s.exr" % (frame, budget, h)) for h in "AB"]
        self.halves = [read_layers(f, layers) for f in files]
        self.depth = [read_layers(f, [DEPTH], 1)[DEPTH] for f in files]
        self.motion = read_layers(files[0], [manifest["vector"]], 2)[manifest["vector"]]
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
                            **features, depth_a=self.depth[0], depth_b=self.depth[1],
                            motion=self.motion, **kw)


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


def run_mode(frames, numbers, mode, preset, warm, chunk, threads, cold=None, options=None):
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
                                      threads=threads, **(options or {}))
        seconds = time.perf_counter() - t0
        state = report["model_state"]
        states[number] = state.to_bytes()
        out.append((image, seconds, report))
        history = report["temporal_history"]
        print("  %-22s frame %3d: %6.2f s%s%s" % (
            mode, number, seconds, " (warm)" if report["warm_start_frames"] else "",
            ", history %.0f%%" % (100 * history["share"]) if history["used"] else ""), flush=True)
    return out, states


def rerun_check(frames, numbers, results, states, preset, threads):
    """Frames 10-15 rerun from the state saved after frame 9 (weights, Adam's moments and the
    frame's output for the history): the full run's bits?"""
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


def study_modes(args):
    """(name, preset, warm-started, chunk, options) of each mode the study runs."""
    no_history = {"temporal_history": False}
    modes = [("paper", "paper", False, 0, {}), ("auto", "auto", False, 0, {}),
             ("paper, warm-started", "paper", True, 0, no_history),
             ("auto, warm-started", "auto", True, 0, no_history),
             ("paper, warm + history", "paper", True, 0, {}),
             ("auto, warm + history", "auto", True, 0, {})]
    if args.chunk:
        modes += [("paper, warm, chunks of %d" % args.chunk, "paper", True, args.chunk, no_history),
                  ("auto, warm + history, chunks of %d" % args.chunk, "auto", True, args.chunk,
                   {})]
    if not args.modes:
        return modes
    unknown = set(args.modes) - {m[0] for m in modes}
    if unknown:
        sys.exit("animation_study: --modes: no mode %s (have: %s)"
                 % (", ".join(sorted(unknown)), "; ".join(m[0] for m in modes)))
    return [m for m in modes if m[0] in args.modes]


def frame_rows(budget, mode, per_frame, frames, numbers):
    """The CSV rows of one mode's frames at one budget."""
    rows = []
    for i, (image, seconds, report) in enumerate(per_frame):
        prev = (per_frame[i - 1][0], frames[i - 1]) if i else (None, None)
        rel, rel_clean, tem, tem_clean = errors(image, frames[i], *prev)
        history = report["temporal_history"] if report else {"used": False}
        rows.append(dict(budget=budget, mode=mode, frame=numbers[i], seconds=seconds,
                         relmse=rel, relmse_clean=rel_clean, temporal=tem,
                         temporal_clean=tem_clean,
                         denoised_share=report["safety_net"]["denoised_share"] if report else "",
                         warm=report["warm_start_frames"] if report else "",
                         history_share=history["share"] if history["used"] else ""))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, help="animation_scene.py's --out folder")
    ap.add_argument("--frames", type=frame_range, default=frame_range("1-24"))
    ap.add_argument("--budgets", type=int, nargs="+", default=[32, 128])
    ap.add_argument("--chunk", type=int, default=8, help="frames per farm task (0: no run)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=str(Path(__file__).with_name("animation_study")))
    ap.add_argument("--modes", nargs="+", metavar="MODE", help="run only these modes")
    ap.add_argument("--save-images", metavar="DIR",
                    help="also write each mode's frames there, as BUDGET_MODE.npy (F x H x W x 3)")
    args = ap.parse_args()
    folder = Path(args.data) / "anim"
    manifest = json.loads((folder / "manifest.json").read_text())
    modes = study_modes(args)
    rows, notes = [], []
    target = None
    for budget in args.budgets:
        print("animation_study: %d spp, frames %d-%d"
              % (budget, args.frames[0], args.frames[-1]), flush=True)
        frames = [Frame(folder, manifest, f, budget) for f in args.frames]
        results = {m: [(f.image(m), "", None) for f in frames] for m in ("noisy", "oidn")}
        independent = {}
        for mode, preset, warm, chunk, options in modes:
            if chunk and budget != args.budgets[0]:
                continue  # the chunks' cost is measured at one budget
            results[mode], states = run_mode(frames, args.frames, mode, preset, warm, chunk,
                                             args.threads, independent.get(preset), options)
            if not warm:
                independent[preset] = (results[mode], states)
            if warm and not chunk and not options:
                check = rerun_check(frames, args.frames, results[mode], states, preset,
                                    args.threads)
                notes.append("%d spp, %s: rerun from the saved state: %s" % (budget, mode, check))
            target = target or results[mode][0][2]["simd_target"]
        for mode, per_frame in results.items():
            if args.save_images:
                Path(args.save_images).mkdir(parents=True, exist_ok=True)
                np.save(Path(args.save_images) / ("%d_%s.npy" % (budget, mode.replace(" ", ""))),
                        np.stack([image for image, _, _ in per_frame]))
            rows += frame_rows(budget, mode, per_frame, frames, args.frames)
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
                  "temporal less OIDN's | denoised share | history share |",
                  "|---|---|---|---|---|---|---|---|"]
        for m in modes:
            mr = [r for r in rs if r["mode"] == m]
            s = mean([r["seconds"] for r in mr])
            t = mean([r["temporal_clean"] for r in mr])
            share = [r["history_share"] for r in mr if r.get("history_share", "") != ""]
            lines.append("| %s | %s | %s | %.5f | %.5f | %+.5f | %s | %s |" % (
                m, "%.2f" % s if s == s else "", "%.1f" % (paper_s / s) if s == s else "",
                mean([r["relmse_clean"] for r in mr]), t, t - oidn_t,
                "%.2f" % mean([r["denoised_share"] for r in mr]) if mr[0]["denoised_share"] != ""
                else "", "%.2f" % mean(share) if share else ""))
        lines.append("")
    lines += ["- " + n for n in notes]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
