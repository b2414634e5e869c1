#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""How soon a cancel request stops a correction, on a 1920x1080 frame (issue 21, item 3).

Three routes, as users cancel:
- sspc.correct() on arrays, and sspc.correct_files() on two 1080p multilayer EXRs (what
  Blender's add-on runs, Esc setting its flag), each with a progress callback that returns
  False once a flag is set; a timer thread sets the flag at chosen moments. Latency: from the
  flag to sspc.Cancelled. A full run without cancelling also records the longest gap between
  two progress calls, which bounds the latency anywhere in the run.
- The command (what Ctrl-C or a farm's SIGTERM does): `sspc` on the same EXRs, SIGINT at
  chosen moments. Latency: from the signal to the process's exit.
After every cancel of the file routes the output folder must be empty (no output, no
temporary file).

The frame is the example frame (examples/data, 128x128) mirror-tiled to 1920x1080.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/cancel_latency.py [--sspc build/bin/sspc]

Writes cancel_latency.md and cancel_latency.json into --out (default benchmarks/).
"""
import argparse
import json
import os
import platform
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))
import scaling  # noqa: E402  (the mirror rule)
import trade  # noqa: E402  (the EXR reader)

EXAMPLE = REPO / "examples" / "data"
PASSES = ["Composite.Combined", "ViewLayer.Combined", "ViewLayer.Denoising Albedo",
          "ViewLayer.Denoising Normal", "ViewLayer.AO"]
# Each case: a name and the options of sspc.correct / the command. paper with one epoch runs
# every stage paper runs (warm-up, steps of 16 patches, inference with the 19x19 window),
# in a tenth of its time: more epochs only repeat the steps.
CASES = [("fast", {"preset": "fast"}),
         ("paper, 1 epoch", {"preset": "paper", "epochs": 1}),
         ("auto, 1 epoch", {"preset": "auto", "epochs": 1})]


def tiled_frame(width, height):
    """{pass: {half: H x W x 3 float32}} of the example, mirror-tiled."""
    frame = {}
    for half in "AB":
        passes = trade.load_passes(EXAMPLE / f"example_{half}.exr", PASSES)
        h0, w0 = passes["ViewLayer.Combined"].shape[:2]
        iy, ix = scaling.mirror_indices(height, h0), scaling.mirror_indices(width, w0)
        for name, img in passes.items():
            frame.setdefault(name, {})[half] = np.ascontiguousarray(img[np.ix_(iy, ix)])
    return frame


def correct_arguments(frame):
    f = frame
    args = (f["ViewLayer.Combined"]["A"], f["ViewLayer.Combined"]["B"],
            f["Composite.Combined"]["A"], f["Composite.Combined"]["B"])
    kw = {"albedo_a": f["ViewLayer.Denoising Albedo"]["A"],
          "albedo_b": f["ViewLayer.Denoising Albedo"]["B"],
          "normal_a": f["ViewLayer.Denoising Normal"]["A"],
          "normal_b": f["ViewLayer.Denoising Normal"]["B"],
          "visibility_a": f["ViewLayer.AO"]["A"], "visibility_b": f["ViewLayer.AO"]["B"]}
    return args, kw


def array_route(sspc, frame):
    """sspc.correct(..., progress) on the frame's arrays."""
    args, kw = correct_arguments(frame)
    return lambda options, progress, folder: sspc.correct(*args, **kw, **options,
                                                          progress=progress)


def file_route(sspc, paths):
    """sspc.correct_files(..., progress) on the frame's EXRs, into `folder`."""
    def run(options, progress, folder):
        sspc.correct_files(str(paths["A"]), str(paths["B"]), str(Path(folder) / "c.exr"),
                           visibility_pass="AO", quiet=True, **options, progress=progress)
    return run


def python_full_run(route, options, folder):
    """One run to the end: its seconds and the longest gap between progress calls."""
    calls = []
    t0 = time.perf_counter()
    route(options, lambda f, s: calls.append((time.perf_counter(), s)) or True, folder)
    end = time.perf_counter()
    stamps = [(t0, "start")] + calls + [(end, "end")]
    gaps = [(b[0] - a[0], b[1]) for a, b in zip(stamps, stamps[1:])]
    worst = max(gaps)
    return {"seconds": end - t0, "progress_calls": len(calls), "longest_gap_s": worst[0],
            "longest_gap_before": worst[1]}


def python_cancel(sspc, route, options, at, folder):
    """Cancels at `at` seconds after the call: (seconds from the request to Cancelled, or
    None when it finished first; what was left in `folder`)."""
    folder = Path(folder)
    folder.mkdir()
    requested = threading.Event()
    when = {}

    def request():
        when["request"] = time.perf_counter()
        requested.set()

    timer = threading.Timer(at, request)
    timer.start()
    latency = None  # finished before the request
    try:
        route(options, lambda f, s: not requested.is_set(), folder)
    except sspc.Cancelled:
        latency = time.perf_counter() - when["request"]
    finally:
        timer.cancel()
    return latency, sorted(p.name for p in folder.iterdir())


def write_exrs(frame, folder):
    """The tiled frame as seed files the command reads (the example's pass names)."""
    import OpenImageIO as oiio
    paths = {}
    for half in "AB":
        names, planes = [], []
        for name, halves in frame.items():
            suffix = "XYZ" if "Normal" in name else "RGB"
            names += [f"{name}.{c}" for c in suffix]
            planes.append(halves[half])
        pixels = np.concatenate(planes, axis=2)
        spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], oiio.FLOAT)
        spec.channelnames = tuple(names)
        spec.attribute("compression", "zip")
        path = Path(folder) / f"tiled_{half}.exr"
        out = oiio.ImageOutput.create(str(path))
        if not out or not out.open(str(path), spec) or not out.write_image(pixels):
            sys.exit(f"cancel_latency: cannot write {path}: {oiio.geterror()}")
        out.close()
        paths[half] = path
    return paths


def command_arguments(options):
    argv = []
    for key, value in options.items():
        argv += [f"--{key.replace('_', '-')}", str(value)]
    return argv + ["--visibility-pass", "AO", "-q"]


def command_cancel(sspc_bin, paths, options, at, folder):
    """SIGINT at `at` s after start: (seconds from the signal to the exit, exit code,
    what was left in the output folder)."""
    out_dir = Path(folder) / f"out_{at}"
    out_dir.mkdir()
    cmd = [str(sspc_bin), str(paths["A"]), str(paths["B"]), "-o", str(out_dir / "c.exr")]
    proc = subprocess.Popen(cmd + command_arguments(options), stderr=subprocess.PIPE)
    time.sleep(at)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    proc.wait()
    latency = time.perf_counter() - sent
    left = sorted(p.name for p in out_dir.iterdir())
    return latency, proc.returncode, left


def command_full_run(sspc_bin, paths, options, folder):
    cmd = [str(sspc_bin), str(paths["A"]), str(paths["B"]), "-o", str(Path(folder) / "full.exr")]
    t0 = time.perf_counter()
    subprocess.run(cmd + command_arguments(options), check=True)
    return time.perf_counter() - t0


def moments(seconds, n):
    """n request times spread over a run of `seconds` (none in its last 5 %)."""
    return [round(seconds * (i + 0.5) / n * 0.95, 2) for i in range(n)]


def route_rows(sspc, route, options, requests, tmp, label):
    """A full run, then a cancel at each of `requests` moments spread over it."""
    (Path(tmp) / f"{label}_full").mkdir()
    full = python_full_run(route, options, Path(tmp) / f"{label}_full")
    cancels = [(at,) + python_cancel(sspc, route, options, at, Path(tmp) / f"{label}_{at}")
               for at in moments(full["seconds"], requests)]
    return {"full": full, "cancel": cancels}


def table(results):
    lines = [f"# Cancel latency at {results['size']} ({results['cpus']} CPUs, "
             f"{results['machine']})", "",
             "Seconds from the cancel request to the end of the call, the most over the "
             "moments tried; the longest gap between two progress calls of a full run bounds "
             "it anywhere in the run.", "",
             "| case | route | run s | longest gap between progress calls s (the stage after) "
             "| cancels | request → stopped s, median / max | left in the output folder |",
             "|---|---|---|---|---|---|---|"]
    for r in results["cases"]:
        for route in ("correct()", "correct_files()", "command"):
            d = r[route]
            full = d["full"]
            done = [c for c in d["cancel"] if c[1] is not None]
            latencies = sorted(c[1] for c in done)
            left = sorted({n for c in done for n in c[-1]}) or ["nothing"]
            gap = (f"{full['longest_gap_s']:.3f} ({full['longest_gap_before']})"
                   if "longest_gap_s" in full else "–")
            stat = (f"{latencies[len(latencies) // 2]:.3f} / {latencies[-1]:.3f}"
                    if latencies else "–")
            extra = ""
            if route == "command":
                extra = f" (exit {sorted({c[2] for c in done})})"
            lines.append(f"| {r['case']} | {route} | {full['seconds']:.1f} | {gap} | "
                         f"{len(done)} of {len(d['cancel'])}{extra} | {stat} | "
                         f"{', '.join(left)} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--requests", type=int, default=4, help="cancel moments per case and route")
    ap.add_argument("--sspc", default=str(REPO / "build" / "bin" / "sspc"))
    ap.add_argument("--cases", nargs="*", help="case names (default: all)")
    ap.add_argument("--out", default=str(HERE))
    args = ap.parse_args()
    import sspc
    width, height = (int(v) for v in args.size.split("x"))
    frame = tiled_frame(width, height)
    cases = [c for c in CASES if not args.cases or c[0] in args.cases]
    results = {"machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
               "size": args.size, "module": sspc.__file__, "command": args.sspc, "cases": []}
    with tempfile.TemporaryDirectory() as tmp:
        paths = write_exrs(frame, tmp)
        for name, options in cases:
            row = {"case": name, "options": options}
            case_dir = Path(tmp) / f"case_{len(results['cases'])}"
            case_dir.mkdir()
            row["correct()"] = route_rows(sspc, array_route(sspc, frame), options,
                                          args.requests, case_dir, "arrays")
            row["correct_files()"] = route_rows(sspc, file_route(sspc, paths), options,
                                                args.requests, case_dir, "files")
            seconds = command_full_run(args.sspc, paths, options, case_dir)
            row["command"] = {"full": {"seconds": seconds},
                              "cancel": [(at,) + command_cancel(args.sspc, paths, options, at,
                                                                case_dir)
                                         for at in moments(seconds, args.requests)]}
            print(json.dumps(row), flush=True)
            results["cases"].append(row)
    out = Path(args.out)
    (out / "cancel_latency.json").write_text(json.dumps(results, indent=1) + "\n")
    (out / "cancel_latency.md").write_text(table(results))
    print(table(results))


if __name__ == "__main__":
    main()
