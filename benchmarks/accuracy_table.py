#!/usr/bin/env python3
"""Seed-averaged accuracy of the paper preset against the official algorithm's figures.

Reads the JSON of `sspc_bench --benchmark_filter=BM_Accuracy --benchmark_format=json` and the
official table in TARGETS.md, and prints a Markdown table: per scene, budget and denoiser the
relMSE of noisy, denoised, ours (mean and range over seeds) and the official mean, with the
ratio ours / official.

    build/benchmarks/sspc_bench --benchmark_filter=BM_Accuracy --benchmark_format=json > acc.json
    benchmarks/accuracy_table.py acc.json ../shared/data/TARGETS.md
"""
import json
import re
import sys
from collections import defaultdict


def official_figures(targets_md):
    """{(scene, spp, denoiser): official mean relMSE} from TARGETS.md's table."""
    figures = {}
    for line in open(targets_md, encoding="utf-8"):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 6 and cells[1].isdigit():
            try:
                figures[(cells[0], cells[1], cells[2])] = float(cells[5])
            except ValueError:
                pass  # "pending"
    return figures


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    runs = json.load(open(sys.argv[1], encoding="utf-8"))["benchmarks"]
    official = official_figures(sys.argv[2])
    by_case = defaultdict(list)
    reference = {}
    for run in runs:
        m = re.match(r"BM_Accuracy/(\w+)/(\d+)/(\w+)/seed:(\d+)", run["name"])
        if not m or "relMSE" not in run:
            continue
        case = m.groups()[:3]
        by_case[case].append(run["relMSE"])
        reference[case] = (run["relMSE noisy"], run["relMSE denoised"])

    print("| scene | spp | denoiser | noisy | denoised | ours: mean | range | n | official | ours/official |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for case in sorted(by_case):
        values = by_case[case]
        mean = sum(values) / len(values)
        noisy, denoised = reference[case]
        ref = official.get(case)
        ratio = f"{mean / ref:.3f}" if ref else "n/a"
        print(f"| {case[0]} | {case[1]} | {case[2]} | {noisy:.5f} | {denoised:.5f} | {mean:.5f} "
              f"| {min(values):.5f}–{max(values):.5f} | {len(values)} "
              f"| {ref if ref else 'n/a'} | {ratio} |")


if __name__ == "__main__":
    main()
