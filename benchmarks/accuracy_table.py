#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Seed-averaged accuracy of the paper preset against the official algorithm's figures.

Reads the JSON of `sspc_bench --benchmark_filter=BM_Accuracy --benchmark_format=json` and the
official table in TARGETS.md, and prints two Markdown tables:

1. the issue's criterion: per scene, budget and denoiser the relMSE of noisy, denoised, ours
   (mean and range over seeds 0, 1, 2) and the official mean, with the ratio ours / official;
2. where the JSON holds more seeds (SSPC_ACCURACY_SEEDS=10), the seed noise: our mean over
   every seed with its standard error, how many standard errors it lies from the official
   mean (our seeds' spread standing in for the official runs', which TARGETS.md gives only as
   a range), and the share of all 3-seed subsets of our seeds whose mean is within 5 % of the
   official figure or below it — how often the criterion holds for a run of 3 seeds.

    SSPC_ACCURACY_SEEDS=10 build/benchmarks/sspc_bench --benchmark_filter=BM_Accuracy \\
        --benchmark_format=json > acc.json
    benchmarks/accuracy_table.py acc.json ../shared/data/TARGETS.md

`accuracy_table.py --compare BEFORE.json AFTER.json` (two runs of the study) prints instead,
per case, the two seed means with their standard errors and their difference in standard
errors of the difference: whether a change of the engine moved the accuracy beyond the seed
noise.
"""
import itertools
import json
import math
import re
import statistics
import sys
from collections import defaultdict

TOLERANCE = 1.05  # the "within 5 % of (or below)"


def official_figures(targets_md):
    """{(scene, spp, denoiser): (official mean relMSE, number of runs)} from TARGETS.md."""
    figures = {}
    for line in open(targets_md, encoding="utf-8"):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 8 and cells[1].isdigit():
            try:
                figures[(cells[0], cells[1], cells[2])] = (float(cells[5]), int(cells[7]))
            except ValueError:
                pass  # "pending"
    return figures


def criterion_table(by_case, reference, official):
    print("| scene | spp | denoiser | noisy | denoised | ours: mean | range | n | official "
          "| ours/official | within 5 % or below | below denoised |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    met = 0
    for case in sorted(by_case):
        values = [v for seed, v in sorted(by_case[case].items()) if seed < 3]
        if not values:
            continue
        mean = sum(values) / len(values)
        noisy, denoised = reference[case]
        ref, _ = official.get(case, (None, 0))
        ratio = f"{mean / ref:.3f}" if ref else "n/a"
        within = "n/a" if not ref else "yes" if mean <= TOLERANCE * ref else "no"
        met += within == "yes"
        below = "yes" if mean < denoised else "no"
        if ref and ref >= denoised:
            below += " (official: no)"
        print(f"| {case[0]} | {case[1]} | {case[2]} | {noisy:.5f} | {denoised:.5f} | {mean:.5f} "
              f"| {min(values):.5f}–{max(values):.5f} | {len(values)} "
              f"| {ref if ref else 'n/a'} | {ratio} | {within} | {below} |")
    print(f"\nWithin 5 % of the official figure or below it: {met} of {len(by_case)}.")


def noise_table(by_case, official):
    print("| scene | spp | denoiser | ours: mean ± s.e. | sd | n | official (n) | ours/official "
          "| s.e. from official | 3-seed subsets within 5 % |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    all_pass = 1.0
    for case in sorted(by_case):
        values = list(by_case[case].values())
        ref, runs = official.get(case, (None, 0))
        if len(values) < 4 or not ref:
            continue
        mean, sd = statistics.fmean(values), statistics.stdev(values)
        z = (mean - ref) / (sd * math.sqrt(1 / len(values) + 1 / runs))
        triples = [sum(t) / 3 for t in itertools.combinations(values, 3)]
        share = sum(t <= TOLERANCE * ref for t in triples) / len(triples)
        all_pass *= share
        print(f"| {case[0]} | {case[1]} | {case[2]} | "
              f"{mean:.5f} ± {sd / math.sqrt(len(values)):.5f} "
              f"| {sd:.5f} | {len(values)} | {ref} ({runs}) | {mean / ref:.3f} | {z:+.2f} "
              f"| {share:.0%} |")
    print(f"\nShare of 3-seed draws that would meet the criterion on every case at once "
          f"(product of the last column): {all_pass:.2%}.")


def compare_table(before, after):
    print("| scene | spp | denoiser | before: mean ± s.e. (n) | after: mean ± s.e. (n) "
          "| after/before | s.e. of the difference apart |")
    print("|---|---|---|---|---|---|---|")
    worst = 0.0
    for case in sorted(set(before) & set(after)):
        a, b = list(before[case].values()), list(after[case].values())
        if len(a) < 2 or len(b) < 2:
            continue
        ma, mb = statistics.fmean(a), statistics.fmean(b)
        sa, sb = statistics.stdev(a) / math.sqrt(len(a)), statistics.stdev(b) / math.sqrt(len(b))
        z = (mb - ma) / math.hypot(sa, sb)
        worst = max(worst, abs(z))
        print(f"| {case[0]} | {case[1]} | {case[2]} | {ma:.5f} ± {sa:.5f} ({len(a)}) "
              f"| {mb:.5f} ± {sb:.5f} ({len(b)}) | {mb / ma:.3f} | {z:+.2f} |")
    print(f"\nLargest distance: {worst:.2f} standard errors of the difference.")


def load_runs(path):
    """({case: {seed: relMSE}}, {case: (noisy, denoised relMSE)}) of a BM_Accuracy JSON."""
    by_case, reference = defaultdict(dict), {}
    for run in json.load(open(path, encoding="utf-8"))["benchmarks"]:
        m = re.match(r"BM_Accuracy/(\w+)/(\d+)/(\w+)/seed:(\d+)", run["name"])
        if not m or "relMSE" not in run:
            continue
        case = m.groups()[:3]
        by_case[case][int(m.group(4))] = run["relMSE"]
        reference[case] = (run["relMSE noisy"], run["relMSE denoised"])
    if not by_case:
        sys.exit(f"accuracy_table: no BM_Accuracy run with a relMSE in {path}")
    return by_case, reference


def main():
    args = sys.argv[1:]
    if len(args) == 3 and args[0] == "--compare":
        compare_table(load_runs(args[1])[0], load_runs(args[2])[0])
        return
    if len(args) != 2:
        sys.exit(__doc__)
    by_case, reference = load_runs(args[0])
    official = official_figures(args[1])
    criterion_table(by_case, reference, official)
    if any(len(v) >= 4 for v in by_case.values()):
        print()
        noise_table(by_case, official)


if __name__ == "__main__":
    main()
