#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Resolution and thread scaling of sspc.correct (issue 6).

Runs each preset on frames of several sizes made by mirror-tiling one 256x256 (or the example's
128x128) frame, each run in its own child process, and records per run: wall and CPU seconds
(user + sys) of correct(), the child's totals (os.wait4), the load average, and the peak memory
that correct() adds above the loaded images (VmHWM reset through /proc/self/clear_refs just
before the call, minus VmRSS then). Then a thread sweep at one size. Writes scaling.md,
scaling.csv and scaling.png into --out, with the bytes per pixel the engine's buffers need
(counted from core/src: the half frames, both network plans, the combination outputs).

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/scaling.py --data ../shared/data

Default: presets fast balanced paper at 256x256 512x512 1024x1024 1920x1080 on all cores,
then 1..N threads at 256x256 (about 16 minutes on an idle 2-core machine; paper at 1920x1080
is most of it). --presets, --sizes, --threads and --thread-size narrow it.
"""
import argparse
import csv
import gc
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from importlib.machinery import SourceFileLoader
from importlib.util import module_from_spec, spec_from_loader
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PRESETS = ("fast", "balanced", "paper")
SIZES = ("256x256", "512x512", "1024x1024", "1920x1080")
FIELDS = ["mode", "preset", "width", "height", "pixels", "threads", "repeat", "seed",
          "wall_s", "cpu_s", "cpu_user_s", "cpu_sys_s", "engine_s",
          "child_wall_s", "child_cpu_s", "child_maxrss_mib",
          "rss_before_mib", "peak_growth_mib", "bytes_per_pixel", "hwm_reset",
          "analytic_mib", "analytic_constant_mib", "analytic_bytes_per_pixel",
          "wall_s_per_mpix", "cpu_s_per_mpix", "adam_steps", "load_start", "load_end",
          "training_s", "inference_s", "planes", "net_inputs", "net_outputs", "window",
          "patch_size", "patch_stride", "batch_size", "hidden_layers", "hidden_width",
          "omp_wait_policy"]
OPTION_FIELDS = ("window", "patch_size", "patch_stride", "batch_size", "hidden_layers",
                 "hidden_width", "memory_budget")


def load_trade():
    """The trade script's EXR reader (one module, no copy of its code)."""
    path = str(REPO / "benchmarks" / "trade.py")
    spec = spec_from_loader("sspc_trade", SourceFileLoader("sspc_trade", path))
    mod = module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def mirror_indices(n_out, n_in):
    """The engine's mirror rule (-1 -> 0, n -> n-1, period 2n): features stay continuous."""
    import numpy as np
    i = np.arange(n_out) % (2 * n_in)
    return np.where(i < n_in, i, 2 * n_in - 1 - i)


def proc_status_kib(key):
    for line in open("/proc/self/status"):
        if line.startswith(key + ":"):
            return int(line.split()[1])
    return 0


def reset_peak():
    """Resets this process's VmHWM to its VmRSS (Linux >= 4.0); False where refused."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def run_one(job):
    """Child mode: load, tile, then one correct(); one JSON line on stdout."""
    import numpy as np
    import sspc
    trade = load_trade()
    layers = ["Composite.Combined", "ViewLayer.Combined", "ViewLayer.Denoising Albedo",
              "ViewLayer.Denoising Normal", "ViewLayer.AO"]
    A, B = trade.load_passes(job["a"], layers), trade.load_passes(job["b"], layers)
    w, h = job["width"], job["height"]
    h0, w0 = A["ViewLayer.Combined"].shape[:2]
    iy, ix = mirror_indices(h, h0), mirror_indices(w, w0)
    tile = lambda img: np.ascontiguousarray(img[np.ix_(iy, ix)], dtype=np.float32)
    A = {k: tile(v) for k, v in A.items()}
    B = {k: tile(v) for k, v in B.items()}
    kw = {}
    for key, layer in (("albedo", "ViewLayer.Denoising Albedo"),
                       ("normal", "ViewLayer.Denoising Normal"), ("visibility", "ViewLayer.AO")):
        if layer in A and layer in B:
            kw[key + "_a"], kw[key + "_b"] = A[layer], B[layer]
    gc.collect()
    rss_before = proc_status_kib("VmRSS")
    hwm_reset = reset_peak()
    hwm_loaded = proc_status_kib("VmHWM")
    r0, t0 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
    image, report = sspc.correct(A["ViewLayer.Combined"], B["ViewLayer.Combined"],
                                 A["Composite.Combined"], B["Composite.Combined"],
                                 preset=job["preset"], seed=job["seed"], threads=job["threads"],
                                 **kw)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_SELF)
    hwm = proc_status_kib("VmHWM") if hwm_reset else r1.ru_maxrss
    t = report.get("timings", {})
    print(json.dumps({
        "wall_s": wall, "cpu_user_s": r1.ru_utime - r0.ru_utime,
        "cpu_sys_s": r1.ru_stime - r0.ru_stime, "engine_s": report.get("total_seconds", 0.0),
        "rss_before_kib": rss_before, "hwm_loaded_kib": hwm_loaded, "hwm_kib": hwm,
        "hwm_reset": hwm_reset, "image_bytes": image.nbytes,
        "training_s": sum(v for k, v in t.items() if k.startswith("training")),
        "inference_s": sum(v for k, v in t.items() if k.startswith("inference")),
        "report": {k: report.get(k) for k in ("options", "adam_steps", "network_inputs",
                                              "network_outputs", "threads", "features",
                                              "inference_slabs", "peak_memory_bytes")}}))


# ---- the engine's buffers, counted from core/src (correct.cpp, half_frame.cpp,
# ---- parameter_network.cpp, patch_grid.cpp) ---------------------------------------------

def patch_grid(width, height, size, stride):
    nx, ny = -(-width // stride), -(-height // stride)
    sx, sy = int((width - nx * stride) / 2), int((height - ny * stride) / 2)  # C++ truncates
    return [(sx + stride * px, sy + stride * py, size, size)
            for py in range(ny) for px in range(nx)]


def patch_domain(width, height, size, stride, margin):
    x0, y0, x1, y1 = 0, 0, width, height
    for (x, y, w, h) in patch_grid(width, height, size, stride):
        x0, y0, x1, y1 = min(x0, x), min(y0, y), max(x1, x + w), max(y1, y + h)
    return x1 - x0 + 2 * margin, y1 - y0 + 2 * margin


def analytic_bytes(width, height, opts, planes, net_inputs, net_outputs, slabs=1):
    """{component: bytes} alive at correct()'s peak (the end of inference), float32 = 4 B.

    Activations are counted padded to 16 channels (oneDNN's nChw16c/nChw8c blocks for 16 and
    15 channels); oneDNN scratchpads, JIT code, weights and Adam state are left out (small).
    The network infers `slabs` slabs of rows (the report's inference_slabs), each reaching
    one row per convolution past it on either side.
    """
    f, px = 4, width * height
    reach = min(height, -(-height // slabs) + 2 * (opts["hidden_layers"] + 1))
    inferred = width * reach  # pixels of one inference pass
    pad_in = -(-net_inputs // 16) * 16
    pad = lambda c: -(-c // 16) * 16
    L, wid, p = opts["hidden_layers"], opts["hidden_width"], opts["patch_size"]
    layer_channels = sum(pad(wid) for _ in range(L)) + pad(net_outputs)
    dw, dh = patch_domain(width, height, p, opts["patch_stride"], opts["window"] // 2)
    n = min(2, 2 * opts["batch_size"])  # kImagesPerNetworkPass (core/src/model_training.cpp)
    return {
        # HalfFrame A and B: every present plane over the mirrored domain, rows + 64 floats
        "half frames": 2 * planes * (dw + 64) * dh * f,
        # training plan (cached until the network dies) and the trainer's buffers: n patches
        "training plan": n * p * p * f * (pad_in            # trainer input (NCHW)
                                          + pad_in          # first layer's blocked source
                                          + 2 * layer_channels  # dst + diff_dst per layer
                                          + 2 * net_outputs),   # user output, trainer grad
        # inference on the whole frame, 2 images at once: input, blocked source, two hidden
        # activations (the plan alternates between them) and the last layer's, the NCHW output
        "inference input": 2 * inferred * pad_in * f,
        "inference blocked source": 2 * inferred * pad_in * f,
        "inference activations": 2 * inferred * (min(L, 2) * pad(wid) + pad(net_outputs)) * f,
        "inference output": 2 * inferred * net_outputs * f,
        "inference output copy": 2 * inferred * net_outputs * f,
        "combination outputs": 2 * 3 * px * f,   # ga, gb
        "python result": 3 * px * f,            # the returned H x W x 3 array
    }


def analytic_per_pixel(opts, planes, net_inputs, net_outputs):
    """The per-pixel slope of analytic_bytes for a large frame (domain overhang -> 0): with a
    memory budget, slabs of a fixed height (here 64 rows) whatever the frame's."""
    slabs = lambda n: n // 64 if opts.get("memory_budget", 0) > 0 else 1
    big = analytic_bytes(8192, 8192, opts, planes, net_inputs, net_outputs, slabs(8192))
    small = analytic_bytes(4096, 4096, opts, planes, net_inputs, net_outputs, slabs(4096))
    return (sum(big.values()) - sum(small.values())) / (8192 * 8192 - 4096 * 4096)


# ---- parent -------------------------------------------------------------------------------

def loadavg():
    try:
        return open("/proc/loadavg").read().split()[0]
    except OSError:
        return ""


def run_child(job):
    """Runs one child; returns (its JSON, wall s, CPU s, max RSS MiB) from os.wait4."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t0 = time.perf_counter()
        p = subprocess.Popen([sys.executable, __file__, "--one", json.dumps(job)],
                             stdout=out, stderr=err)
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        out.seek(0), err.seek(0)
        if p.returncode != 0:
            sys.exit(f"scaling: {job['preset']} {job['width']}x{job['height']} failed "
                     f"(rc {p.returncode}):\n{err.read()}")
        res = json.loads(out.read().strip().splitlines()[-1])
    return res, wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024.0


def measure(mode, preset, size, threads, repeat, args, frame):
    w, h = size
    job = {"a": frame[0], "b": frame[1], "width": w, "height": h, "preset": preset,
           "threads": threads, "seed": args.seed}
    load_start = loadavg()
    res, child_wall, child_cpu, child_rss = run_child(job)
    rep = res["report"]
    opts = rep["options"]
    planes = 6 + 3 * ("albedo" in rep["features"]) + 3 * ("normal" in rep["features"]) + \
        ("visibility" in rep["features"]) + ("depth" in rep["features"])
    parts = analytic_bytes(w, h, opts, planes, rep["network_inputs"], rep["network_outputs"],
                           rep.get("inference_slabs") or 1)
    px = w * h
    growth = (res["hwm_kib"] - res["rss_before_kib"]) * 1024.0
    cpu = res["cpu_user_s"] + res["cpu_sys_s"]
    row = {"mode": mode, "preset": preset, "width": w, "height": h, "pixels": px,
           "threads": rep["threads"], "repeat": repeat, "seed": args.seed,
           "wall_s": res["wall_s"], "cpu_s": cpu, "cpu_user_s": res["cpu_user_s"],
           "cpu_sys_s": res["cpu_sys_s"], "engine_s": res["engine_s"],
           "child_wall_s": child_wall, "child_cpu_s": child_cpu, "child_maxrss_mib": child_rss,
           "rss_before_mib": res["rss_before_kib"] / 1024.0, "peak_growth_mib": growth / 2**20,
           "bytes_per_pixel": growth / px, "hwm_reset": res["hwm_reset"],
           "analytic_mib": sum(parts.values()) / 2**20,
           "analytic_constant_mib": parts["training plan"] / 2**20,
           "analytic_bytes_per_pixel": analytic_per_pixel(opts, planes, rep["network_inputs"],
                                                          rep["network_outputs"]),
           "wall_s_per_mpix": res["wall_s"] / px * 1e6, "cpu_s_per_mpix": cpu / px * 1e6,
           "adam_steps": rep["adam_steps"], "load_start": load_start, "load_end": loadavg(),
           "training_s": res["training_s"], "inference_s": res["inference_s"],
           "planes": planes, "net_inputs": rep["network_inputs"],
           "inference_slabs": rep.get("inference_slabs") or 1,
           "process_peak_mib": (rep.get("peak_memory_bytes") or 0) / 2**20,
           "net_outputs": rep["network_outputs"], **{k: opts[k] for k in OPTION_FIELDS},
           "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY", ""),
           "_parts": parts}
    print(f"[{mode}] {preset} {w}x{h} threads={row['threads']}: wall {row['wall_s']:.2f} s, "
          f"CPU {cpu:.2f} s ({row['cpu_s_per_mpix']:.1f} CPU s/Mpx), +{row['peak_growth_mib']:.0f}"
          f" MiB ({row['bytes_per_pixel']:.0f} B/px; counted {row['analytic_mib']:.0f} MiB; "
          f"{row['inference_slabs']} slabs; process peak {row['process_peak_mib']:.0f} MiB), "
          f"load {load_start} -> {row['load_end']}", flush=True)
    return row


def read_csv(path):
    """Rows of an earlier scaling.csv, numbers parsed and the counted buffers recomputed."""
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for k, v in r.items():
                if k in ("mode", "preset", "hwm_reset", "omp_wait_policy"):
                    continue
                try:
                    r[k] = int(v)
                except ValueError:
                    r[k] = float(v) if v not in ("", None) else ""
            opts = {k: r.get(k, 0) for k in OPTION_FIELDS}  # runs before memory_budget: 0
            r["_parts"] = analytic_bytes(r["width"], r["height"], opts, r["planes"],
                                         r["net_inputs"], r["net_outputs"],
                                         r.get("inference_slabs") or 1)
            r["analytic_mib"] = sum(r["_parts"].values()) / 2**20
            r["analytic_constant_mib"] = r["_parts"]["training plan"] / 2**20
            r["analytic_bytes_per_pixel"] = analytic_per_pixel(opts, r["planes"], r["net_inputs"],
                                                               r["net_outputs"])
            rows.append(r)
    return rows


def fit_line(xs, ys):
    """Least-squares y = a + b x; (a, b), or (nan, nan) for fewer than 2 distinct x."""
    n = len(xs)
    if n < 2 or len(set(xs)) < 2:
        return float("nan"), float("nan")
    mx, my = sum(xs) / n, sum(ys) / n
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return my - b * mx, b


def median(v):
    v = sorted(v)
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def machine_header():
    cpu, cores = "unknown CPU", os.cpu_count()
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        info = dict(line.split(":", 1) for line in out.splitlines() if ":" in line)
        cpu = info.get("Model name", cpu).strip()
        cores = f"{info.get('CPU(s)', '?').strip()} CPUs, " \
                f"{info.get('Core(s) per socket', '?').strip()} cores per socket, " \
                f"{info.get('Thread(s) per core', '?').strip()} thread(s) per core"
    except OSError:
        pass
    return f"{cpu} ({cores}), {platform.system()} {platform.release()}"


def load_text(v):
    return f"{float(v):.2f}" if v not in ("", None) else ""


def grouped(rows, mode):
    """{(preset, w, h, threads): [rows]} for one mode."""
    g = {}
    for r in rows:
        if r["mode"] == mode:
            g.setdefault((r["preset"], r["width"], r["height"], r["threads"]), []).append(r)
    return g


def write_outputs(rows, out, args, frame_name):
    with open(out / "scaling.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    loads = [float(r["load_start"]) for r in rows if r["load_start"]]
    md = ["# sspc scaling\n\n",
          f"`{' '.join(sys.argv)}`\n\n",
          f"Machine: {machine_header()}. Frame: {frame_name}, mirror-tiled to each size; "
          f"seed {args.seed}; one child process per run; "
          "OMP_WAIT_POLICY="
          f"{' / '.join(sorted({r.get('omp_wait_policy') or '(unset)' for r in rows}))}. "
          "Load average "
          f"(1 min) at the runs' starts: {min(loads):.2f}–{max(loads):.2f}.\n\n" if loads else "",
          "wall = sspc.correct() in the child; CPU = user + sys of the child during "
          "correct() (all threads); peak = VmHWM during correct() minus VmRSS before it "
          "(the loaded, tiled images are not counted); counted = the engine's buffers "
          "alive at the peak (benchmarks/scaling.py: analytic_bytes).\n"]
    size_rows = grouped(rows, "size")
    if size_rows:
        md.append("\n## Resolution scaling\n\n"
                  "| preset | size | Mpx | threads | wall s | CPU s | wall s/Mpx | CPU s/Mpx "
                  "| Adam steps | peak MiB | B/px measured | counted MiB | load |\n"
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for (preset, w, h, t), rs in size_rows.items():
            wall, cpu = median([r["wall_s"] for r in rs]), median([r["cpu_s"] for r in rs])
            peak = median([r["peak_growth_mib"] for r in rs])
            px = w * h
            md.append(f"| {preset} | {w}×{h} | {px / 1e6:.3f} | {t} | {wall:.2f} | {cpu:.2f} "
                      f"| {wall / px * 1e6:.2f} | {cpu / px * 1e6:.2f} | {rs[0]['adam_steps']} "
                      f"| {peak:.0f} | {peak * 2**20 / px:.0f} | {rs[0]['analytic_mib']:.0f} "
                      f"| {load_text(rs[0]['load_start'])} |\n")
        md.append("\nLeast-squares fits over the sizes, per preset (peak = constant + slope × "
                  "pixels; CPU = constant + slope × pixels):\n\n"
                  "| preset | peak constant MiB | peak slope B/px | counted slope B/px "
                  "| counted constant MiB (training plan) | CPU s/Mpx (slope) "
                  "| CPU constant s |\n|---|---|---|---|---|---|---|\n")
        for preset in dict.fromkeys(r["preset"] for r in rows if r["mode"] == "size"):
            keys = [k for k in size_rows if k[0] == preset]
            px = [k[1] * k[2] for k in keys]
            peak = [median([r["peak_growth_mib"] for r in size_rows[k]]) * 2**20 for k in keys]
            cpu = [median([r["cpu_s"] for r in size_rows[k]]) for k in keys]
            a, b = fit_line(px, peak)
            ca, cb = fit_line(px, cpu)
            r0 = size_rows[keys[0]][0]
            md.append(f"| {preset} | {a / 2**20:.0f} | {b:.0f} "
                      f"| {r0['analytic_bytes_per_pixel']:.0f} "
                      f"| {r0['analytic_constant_mib']:.0f} | {cb * 1e6:.2f} | {ca:.2f} |\n")
        md.append("\nThe counted buffers at the peak, per preset at its largest size (MiB):\n\n")
        for preset in dict.fromkeys(r["preset"] for r in rows if r["mode"] == "size"):
            keys = [k for k in size_rows if k[0] == preset]
            k = max(keys, key=lambda k: k[1] * k[2])
            parts = size_rows[k][0]["_parts"]
            md.append(f"- {preset} {k[1]}×{k[2]}: " + ", ".join(
                f"{name} {v / 2**20:.0f} ({v / (k[1] * k[2]):.0f} B/px)"
                for name, v in parts.items()) + "\n")
    thread_rows = grouped(rows, "threads")
    if thread_rows:
        md.append("\n## Thread scaling\n\n| preset | size | threads | wall s | CPU s "
                  "| speed-up (wall) vs 1 thread | load |\n|---|---|---|---|---|---|---|\n")
        for (preset, w, h, t), rs in thread_rows.items():
            wall, cpu = median([r["wall_s"] for r in rs]), median([r["cpu_s"] for r in rs])
            one = [median([r["wall_s"] for r in v]) for k, v in thread_rows.items()
                   if k[0] == preset and k[1:3] == (w, h) and k[3] == 1]
            sp = f"{one[0] / wall:.2f}×" if one else ""
            md.append(f"| {preset} | {w}×{h} | {t} | {wall:.2f} | {cpu:.2f} | {sp} "
                      f"| {load_text(rs[0]['load_start'])} |\n")
        md.append(f"\nThis machine has {os.cpu_count()} logical CPUs; more threads were not "
                  "measured.\n")
    (out / "scaling.md").write_text("".join(md))
    plot(rows, out / "scaling.png")


def plot(rows, path):
    size_rows = grouped(rows, "size")
    if not size_rows:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    presets = list(dict.fromkeys(k[0] for k in size_rows))
    for i, preset in enumerate(presets):
        keys = sorted((k for k in size_rows if k[0] == preset), key=lambda k: k[1] * k[2])
        px = [k[1] * k[2] for k in keys]
        cpu = [median([r["cpu_s_per_mpix"] for r in size_rows[k]]) for k in keys]
        wall = [median([r["wall_s_per_mpix"] for r in size_rows[k]]) for k in keys]
        bpp = [median([r["bytes_per_pixel"] for r in size_rows[k]]) for k in keys]
        counted = [size_rows[k][0]["analytic_mib"] * 2**20 / (k[1] * k[2]) for k in keys]
        c = f"C{i}"
        ax1.plot(px, cpu, "o-", color=c, label=f"{preset}: CPU s")
        ax1.plot(px, wall, "s--", color=c, alpha=0.6, label=f"{preset}: wall s")
        ax2.plot(px, bpp, "o-", color=c, label=f"{preset}: measured")
        ax2.plot(px, counted, "x:", color=c, label=f"{preset}: counted buffers")
        ax2.axhline(size_rows[keys[0]][0]["analytic_bytes_per_pixel"], color=c, linewidth=0.7,
                    alpha=0.5)
    for ax in (ax1, ax2):
        ax.set_xscale("log")
        dims = sorted({(k[1], k[2]) for k in size_rows}, key=lambda s: s[0] * s[1])
        ax.set_xticks([w * h for (w, h) in dims])
        ax.set_xticklabels([f"{w}×{h}" for (w, h) in dims], fontsize=7)
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_xlabel("frame size (pixels, log)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    ax1.set_ylabel("seconds per megapixel")
    ax1.set_title("time per megapixel (flat = linear in pixels)")
    ax1.set_yscale("log")
    ax2.set_ylabel("peak memory added by correct() / pixels [bytes]")
    ax2.set_title("bytes per pixel (thin lines: counted asymptote)")
    ax2.set_ylim(bottom=0)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def parse_size(text):
    w, _, h = text.lower().partition("x")
    return int(w), int(h or w)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--data", help="data folder (../shared/data layout); default: the repo's "
                    "example frame")
    ap.add_argument("--scene", default="cornell", help="scene of --data (default cornell)")
    ap.add_argument("--spp", default="128", help="budget of --data (default 128)")
    ap.add_argument("--presets", nargs="+", default=list(PRESETS))
    ap.add_argument("--sizes", nargs="*", default=list(SIZES),
                    help="WxH (or N for NxN); none: skip the resolution sweep")
    ap.add_argument("--threads", nargs="*", type=int,
                    default=list(range(1, (os.cpu_count() or 1) + 1)),
                    help="thread counts of the thread sweep (default 1..cores); none: skip it")
    ap.add_argument("--thread-size", default="256x256", help="frame size of the thread sweep")
    ap.add_argument("--size-threads", type=int, default=0,
                    help="threads of the resolution sweep (default 0: all cores; 1 gives CPU "
                    "seconds free of OpenMP spin-waiting on a loaded machine)")
    ap.add_argument("--repeats", type=int, default=1, help="runs per point (medians reported)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(REPO / "benchmarks" / "scaling_out"))
    ap.add_argument("--report-only", metavar="CSV",
                    help="run nothing: rewrite scaling.md/png (and csv) in --out from this CSV")
    ap.add_argument("--one", help=argparse.SUPPRESS)  # child mode: a JSON job
    args = ap.parse_args()
    if args.one:
        return run_one(json.loads(args.one))

    if args.data:
        base = Path(args.data) / args.scene / f"{args.scene}_{args.spp}spp_"
        frame = (str(base) + "A.exr", str(base) + "B.exr")
        frame_name = f"{args.scene} {args.spp} spp (bilateral) from {args.data}"
    else:
        d = REPO / "examples" / "data"
        frame = (str(d / "example_A.exr"), str(d / "example_B.exr"))
        frame_name = "the repository's example frame (examples/data, 128×128)"
    for p in frame:
        if not Path(p).exists():
            sys.exit(f"scaling: {p} not found")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.report_only:
        write_outputs(read_csv(args.report_only), out, args, frame_name)
        return print(f"scaling: wrote {out / 'scaling.md'}, {out / 'scaling.csv'}, "
                     f"{out / 'scaling.png'}")
    sizes = [parse_size(s) for s in args.sizes]
    ncores = os.cpu_count() or 1
    plan = [("size", p, s, args.size_threads) for p in args.presets for s in sizes]
    tsize = parse_size(args.thread_size)
    plan += [("threads", p, tsize, t) for p in args.presets for t in args.threads]
    print(f"scaling: {len(plan) * args.repeats} runs -> {out}; {machine_header()}", flush=True)
    rows = []
    for mode, preset, size, threads in plan:
        for rep in range(args.repeats):
            # a thread-sweep point that the resolution sweep ran already is reused
            reuse = [r for r in rows if mode == "threads" and r["mode"] == "size"
                     and r["preset"] == preset and (r["width"], r["height"]) == size
                     and r["threads"] == (threads or ncores) and r["repeat"] == rep]
            row = dict(reuse[0], mode="threads") if reuse else \
                measure(mode, preset, size, threads, rep, args, frame)
            rows.append(row)
            write_outputs(rows, out, args, frame_name)  # partial results survive
    print(f"scaling: wrote {out / 'scaling.md'}, {out / 'scaling.csv'}, {out / 'scaling.png'}")


if __name__ == "__main__":
    main()
