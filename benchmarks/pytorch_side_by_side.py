#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Times sspc's `paper` preset against the PyTorch port of the official algorithm, side by side.

Both run on the same frame, the same cores and the same thread count, one after the other
and alternating for --repeats rounds, so that a drift of the machine's speed falls on both;
the ratio is of the medians. The PyTorch side is benchmarks/pytorch_trace.py (METHOD.md
re-implemented in PyTorch, nothing of core/ used). Prints, and writes to --out as
pytorch_side_by_side.md, the seconds per stage of each run, the SIMD target each dispatched
to (Highway's for sspc, ATen's CPU capability for PyTorch) and the ratio.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/pytorch_side_by_side.py \\
        --data ../shared/data --case cornell/128spp/- --repeats 3

Needs python3-torch (a Debian package; a study, not a test).
"""
import argparse
import importlib.machinery
import platform
import re
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
trace = importlib.machinery.SourceFileLoader("pytorch_trace",
                                             str(HERE / "pytorch_trace.py")).load_module()
torch = trace.torch


def torch_capability():
    """ATen's dispatch level ("AVX2", "AVX512", ...), from the build's configuration text."""
    m = re.search(r"CPU capability usage: (\S+)", torch.__config__.show())
    return m[1] if m else "unknown"


def cpu_name():
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", default=str(HERE.parent / "examples" / "data"))
    ap.add_argument("--case", default=None,
                    help="scene/budget/denoiser as in trade.csv (default: the first case)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1, help="alternating rounds (medians)")
    ap.add_argument("--out", default=str(HERE / "pytorch_trace_out"))
    args = ap.parse_args()
    if args.repeats < 1:
        sys.exit("pytorch_side_by_side: --repeats must be at least 1")
    torch.set_num_threads(args.threads)
    import sspc
    cases = [c for c in trace.trade.find_cases(args.data)
             if args.case is None or "/".join(c[:3]) == args.case]
    if not cases:
        sys.exit(f"pytorch_side_by_side: no case of --data {args.data} matches --case "
                 f"{args.case}")
    scene, budget, den, a, b, ref = cases[0]
    name = f"{scene}/{budget}/{den}"
    A, B = trace.trade.load_passes(a, trace.LAYERS), trace.trade.load_passes(b, trace.LAYERS)
    ref = trace.trade.load_passes(ref, ["ViewLayer.Combined"])["ViewLayer.Combined"]
    features = {f"{k}_{h}": P[layer] for h, P in (("a", A), ("b", B))
                for k, layer in (("albedo", trace.LAYERS[2]), ("normal", trace.LAYERS[3]),
                                 ("visibility", trace.LAYERS[4]))}
    rows, ours_s, port_s = [], [], []
    for round_ in range(args.repeats):
        print(f"{name}, round {round_ + 1} of {args.repeats}: sspc paper", flush=True)
        t0 = time.perf_counter()
        ours, report = sspc.correct(A["ViewLayer.Combined"], B["ViewLayer.Combined"],
                                    A["Composite.Combined"], B["Composite.Combined"],
                                    preset="paper", seed=args.seed, threads=args.threads,
                                    **features)
        ours_s.append(time.perf_counter() - t0)
        stages = ", ".join(f"{k} {v:.2f}" for k, v in report["timings"].items())
        rows.append(f"| {round_ + 1} | sspc paper | {report['simd_target']} | {args.threads} | "
                    f"{ours_s[-1]:.2f} | {stages} | {sspc.metrics.relmse(ours, ref):.5f} |")
        print(rows[-1], flush=True)
        print(f"{name}, round {round_ + 1}: PyTorch port", flush=True)
        timings = {}
        t0 = time.perf_counter()
        port, _, _ = trace.train_and_correct(A, B, args.seed, 20, lambda s: None, timings)
        port_s.append(time.perf_counter() - t0)
        stages = ", ".join(f"{k} {v:.2f}" for k, v in timings.items())
        rows.append(f"| {round_ + 1} | PyTorch {torch.__version__} | {torch_capability()} | "
                    f"{torch.get_num_threads()} | {port_s[-1]:.2f} | {stages} | "
                    f"{sspc.metrics.relmse(port, ref):.5f} |")
        print(rows[-1], flush=True)
    ratio = statistics.median(port_s) / statistics.median(ours_s)
    text = "\n".join([
        f"{name}, seed {args.seed}, {cpu_name()}, {args.threads} threads, "
        f"{time.strftime('%Y-%m-%d')}", "",
        "| round | run | target | threads | wall s | stages (s) | relMSE |",
        "|---|---|---|---|---|---|---|", *rows, "",
        f"**PyTorch / sspc paper: {ratio:.1f}×** (medians {statistics.median(port_s):.2f} s "
        f"and {statistics.median(ours_s):.2f} s over {args.repeats} rounds)", ""])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "pytorch_side_by_side.md").write_text(text)
    print(text)
    print(f"wrote {out / 'pytorch_side_by_side.md'}")


if __name__ == "__main__":
    main()
