#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Speed-accuracy trade study for sspc (issue 6).

For every scene and sample budget in a data folder, runs each preset (fast, balanced, paper),
an epoch sweep and a window sweep (other options = paper), each configuration in its own child
process, and records wall time (around sspc.correct), the child's peak RSS and the relMSE of
the corrected, denoised and noisy images against the reference.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/trade.py [--quick] [--data ../shared/data]

--seeds "0 1 2" repeats every configuration per seed (trade.md then adds seed averages and the
presets' relMSE reductions relative to the denoised input); --presets "" and --epochs ""
--windows "" leave those parts out; --cases "fence/128spp/*" keeps the cases whose
scene/budget/denoiser matches one of the patterns (shell globs); --merge old.csv adds the new
runs to an earlier trade.csv (a new run replaces an old one of the same case, configuration and
seed); with --resume it runs only what that CSV lacks (an interrupted study goes on). A sweep
point whose options are the paper preset's (epochs=20, window=19) is not run again where the
paper preset's run of that case and seed exists (here or in --merge): its row is that run's
(same options, seed and threads give bit-identical output), marked same_as=paper.

Data layout: <dir>/**/<scene>_<spp>spp_{A,B}[_<denoiser>].exr + <scene>_ref.exr (the repo's
example frame example_{A,B,ref}.exr works too). Passes: denoised = Composite.Combined,
noisy = ViewLayer.Combined, features ViewLayer.Denoising Albedo / Denoising Normal,
visibility ViewLayer.AO. A scene folder whose manifest.json names "denoisers" (the validation
set of benchmarks/validation_scenes.py: Blender 4.5 files holding Cycles' OIDN in
ViewLayer.Combined and a Bilateral Blur in Composite.Combined) gives one case per denoiser, with
its "noisy" pass as the noisy image. The manifest's "split" says whether a scene is one the
presets were tuned on (../shared/data: "shared") or not ("validation"); trade.md summarises
the two sets apart, with issue 22's targets. --data may name several folders. Writes
trade.md, trade.csv and trade.png into --out.
"""
import argparse
import collections
import csv
import fnmatch
import functools
import json
import math
import os
import re
import resource
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PRESETS = ("fast", "balanced", "auto", "paper")
FIELDS = ["split", "scene", "budget", "denoiser", "kind", "config", "preset", "epochs", "window",
          "seed", "seconds", "cpu_seconds", "peak_mib", "loaded_mib", "relmse_noisy",
          "relmse_denoised",
          "relmse_corrected",
          "rel_to_denoised", "denoised_share", "same_as", "load", "note"]
NAME = re.compile(r"^(?P<scene>.+?)(?:_(?P<spp>\d+)spp)?_A(?:_(?P<den>\w+))?\.exr$")


Case = collections.namedtuple("Case", "scene budget denoiser a b ref")
SHARED_PASSES = {"noisy": "ViewLayer.Combined", "denoised": "Composite.Combined"}
FEATURE_LAYERS = {"albedo": "ViewLayer.Denoising Albedo", "normal": "ViewLayer.Denoising Normal",
                  "visibility": "ViewLayer.AO"}


@functools.lru_cache(maxsize=None)
def manifest(folder):
    """The scene folder's manifest.json, or {} where there is none."""
    path = Path(folder) / "manifest.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def find_cases(data):
    """[Case(scene, budget, denoiser, A path, B path, ref path)] for every A/B pair with a
    reference, one per denoiser where the scene's manifest names several."""
    cases = []
    for a in sorted(Path(data).rglob("*_A*.exr")):
        m = NAME.match(a.name)
        if not m:
            continue
        scene, spp, den = m["scene"], m["spp"], m["den"]
        prefix, suffix = scene + (f"_{spp}spp" if spp else ""), f"_{den}" if den else ""
        b = a.with_name(f"{prefix}_B{suffix}.exr")
        ref = a.with_name(f"{scene}_ref.exr")
        if b.exists() and ref.exists():
            budget = f"{spp}spp" if spp else "-"
            dens = [den] if den else list(manifest(a.parent).get("denoisers", {})) or ["-"]
            cases += [Case(scene, budget, d, str(a), str(b), str(ref)) for d in dens]
    return cases


def select_cases(cases, patterns, data):
    """The cases whose scene/budget/denoiser matches one of the glob patterns (--cases)."""
    kept = [c for c in cases
            if any(fnmatch.fnmatchcase(f"{c.scene}/{c.budget}/{c.denoiser}", p) for p in patterns)]
    if not kept:
        sys.exit(f"trade: no case of --data {' '.join(data)} matches --cases {' '.join(patterns)}")
    return kept


def case_layout(case):
    """{"split", "noisy", "denoised"}: the case's set (tuning or validation) and the layers that
    hold its noisy and denoised images."""
    man = manifest(Path(case.a).parent)
    den = man.get("denoisers", {}).get(case.denoiser)
    split = "validation" if man.get("split") == "validation" else "tuning"
    passes = SHARED_PASSES if den is None else {"noisy": man["noisy"], "denoised": den["pass"]}
    return dict(passes, split=split)


def load_passes(path, layers):
    """{layer: H x W x 3 float32} for the named layers (missing layers are left out)."""
    import OpenImageIO as oiio
    buf = oiio.ImageBuf(str(path))
    names = list(buf.spec().channelnames)
    pixels = buf.get_pixels(oiio.FLOAT)
    if pixels is None or pixels.size == 0:
        sys.exit(f"trade: cannot read {path}: {buf.geterror()}")
    out = {}
    for layer in layers:
        idx = [i for i, n in enumerate(names) if n.rsplit(".", 1)[0] == layer][:3]
        if idx:
            out[layer] = pixels[:, :, idx].copy()
    return out


def feature_kwargs(A, B):
    """sspc.correct's feature arguments (albedo_a, albedo_b, ...) from the halves' passes, for
    each feature both halves hold."""
    return {f"{key}_{h}": P[layer] for key, layer in FEATURE_LAYERS.items()
            if layer in A and layer in B for h, P in (("a", A), ("b", B))}


def run_one(job):
    """Child mode: one configuration, one JSON line on stdout."""
    import sspc
    noisy, denoised = job["noisy"], job["denoised"]
    layers = [noisy, denoised] + list(FEATURE_LAYERS.values())
    A, B = load_passes(job["a"], layers), load_passes(job["b"], layers)
    ref = load_passes(job["ref"], ["ViewLayer.Combined"])["ViewLayer.Combined"]
    kw = feature_kwargs(A, B)
    kw.update(job["overrides"])
    loaded_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux
    try:
        load = float(open("/proc/loadavg").read().split()[0])  # 1-minute load at the start
    except OSError:
        load = ""
    r0, t0 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
    image, report = sspc.correct(A[noisy], B[noisy], A[denoised], B[denoised],
                                 preset=job["preset"], **kw)
    seconds = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_SELF)  # user + sys of every thread
    cpu_seconds = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    rel = sspc.metrics.relmse
    y, z = 0.5 * (A[noisy] + B[noisy]), 0.5 * (A[denoised] + B[denoised])
    opts = report.get("options", {})
    print(json.dumps({
        "seconds": seconds, "cpu_seconds": cpu_seconds, "load": load,
        "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "loaded_mib": loaded_mib,
        "relmse_noisy": rel(y, ref), "relmse_denoised": rel(z, ref),
        "relmse_corrected": rel(image, ref),
        "epochs": opts.get("epochs", ""), "window": opts.get("window", ""),
        # The share of the output the safety net gave back to the denoised image (0 without).
        "denoised_share": report["safety_net"]["denoised_share"]}))


def configs(args):
    """[(kind, label, preset, overrides)] for one case."""
    out = [("preset", p, p, {}) for p in args.presets]
    if not args.quick:
        out += [("epochs", f"epochs={e}", "paper", {"epochs": e}) for e in args.epochs]
        out += [("window", f"window={w}", "paper", {"window": w}) for w in args.windows]
    return out


def case_key(r):
    return (r["scene"], r["budget"], r["denoiser"])


def run_key(r):
    """A row's run: its case, configuration and seed (a newer row of the same run replaces it)."""
    return (case_key(r), r["config"], int(r["seed"]))


def config_order(r):
    """Presets (fastest first), then the epoch sweep, then the window sweep, ascending."""
    kind = {"preset": 0, "epochs": 1, "window": 2}.get(r["kind"], 3)
    rank = PRESETS.index(r["preset"]) if r["kind"] == "preset" and r["preset"] in PRESETS else 0
    value = int(r["epochs"] or 0) if r["kind"] == "epochs" else int(r["window"] or 0)
    return (kind, rank, value if kind else 0)


def sort_rows(rows):
    return sorted(rows, key=lambda r: (case_key(r), config_order(r), int(r["seed"])))


def read_csv(path):
    """Rows of an earlier trade.csv; numbers parsed, a missing seed column read as 0."""
    numeric = ("seconds", "cpu_seconds", "load", "peak_mib", "loaded_mib", "relmse_noisy",
               "relmse_denoised", "relmse_corrected", "rel_to_denoised", "denoised_share")
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            r = {k: r.get(k, "") for k in FIELDS}
            r["seed"] = int(r["seed"] or 0)
            r["split"] = r["split"] or "tuning"  # CSVs from before the validation set
            for k in numeric:
                r[k] = float(r[k]) if r[k] not in ("", None) else ""
            rows.append(r)
    return rows


def seed_means(rows):
    """{(case, config): {"n", "seconds", "cpu_seconds", "relmse_corrected", ...}}: seed means."""
    groups = {}
    for r in rows:
        groups.setdefault((case_key(r), r["config"]), []).append(r)
    out = {}
    for key, rs in groups.items():
        mean = lambda k: (mean_of([r[k] for r in rs]) if all(r[k] != "" for r in rs) else "")
        out[key] = {"n": len(rs), "seeds": sorted(int(r["seed"]) for r in rs),
                    "loaded": any(loaded(r) for r in rs),
                    "seconds": mean("seconds"), "cpu_seconds": mean("cpu_seconds"),
                    "relmse_corrected": mean("relmse_corrected"),
                    "denoised_share": mean("denoised_share"),
                    "relmse_denoised": rs[0]["relmse_denoised"],
                    "rel_to_denoised": mean("relmse_corrected") / rs[0]["relmse_denoised"],
                    "se": standard_error([r["rel_to_denoised"] for r in rs]),
                    "row": rs[0]}
    return out


def mean_of(values):
    """The mean, exactly the value where all are equal (ten seeds that all fell back to the
    denoised image are not 1 ulp worse than it)."""
    if all(v == values[0] for v in values):
        return values[0]
    return math.fsum(values) / len(values)


def geometric_mean(values):
    return math.exp(sum(map(math.log, values)) / len(values))


def standard_error(values):
    """Standard error of the mean of values (0 for fewer than two)."""
    n = len(values)
    if n < 2:
        return 0.0
    mean = mean_of(values)
    return math.sqrt(math.fsum((v - mean) ** 2 for v in values) / (n - 1) / n)


def loaded(r):
    """Whether a run was timed on a busy machine: a note, or a 1-minute load above the core
    count + 1 (the study's own runs keep the load near the core count on an idle machine)."""
    return bool(r.get("note")) or (r.get("load") not in ("", None)
                                   and float(r["load"]) > (os.cpu_count() or 1) + 1)


def fmt(v, spec):
    return "" if v == "" else format(v, spec)


def preset_summary(rows):
    """Markdown, for the tuning and the validation scenes apart: per case and averaged,
    reduction = 1 - relMSE(corrected)/relMSE(denoised) of each preset's seed mean; fraction
    kept = mean reduction(p) / mean reduction(paper); the geometric mean and the worst case of
    corrected/denoised; the share of the frame the safety net gave back to the denoised input."""
    rows = [r for r in rows if r["kind"] == "preset"]
    return "".join(split_summary([r for r in rows if r["split"] == split], split)
                   for split in ("tuning", "validation"))


def split_summary(rows, split):
    means = seed_means(rows)
    presets = [p for p in PRESETS if any(k[1] == p for k in means)]
    cases = sorted({k[0] for k in means if all((k[0], p) in means for p in presets)})
    if not presets or not cases:
        return ""
    seeds = sorted({s for k, v in means.items() if k[0] in cases for s in v["seeds"]})
    head = " | ".join(f"{p}: relMSE | {p}: reduction" for p in presets)
    what = {"tuning": "scenes the presets were tuned on",
            "validation": "scenes the presets were not tuned on"}[split]
    md = [f"\n## Presets on the {split} set, seed averages ({what}: {len(cases)} cases, seeds "
          f"{' '.join(map(str, seeds))})\n\n"
          "reduction = 1 − mean over seeds of relMSE(corrected) / relMSE(denoised); "
          "the means below are over cases.\n\n"
          f"| scene | budget | denoiser | n | relMSE denoised | {head} |\n"
          f"|{'---|' * (5 + 2 * len(presets))}\n"]
    red = {p: [] for p in presets}
    for c in cases:
        cells = []
        for p in presets:
            m = means[(c, p)]
            red[p].append(1.0 - m["rel_to_denoised"])
            cells.append(f"{m['relmse_corrected']:.5f} | {100 * red[p][-1]:.1f} %")
        n = "/".join(str(means[(c, p)]["n"]) for p in presets)
        md.append(f"| {c[0]} | {c[1]} | {c[2]} | {n} | "
                  f"{means[(c, presets[0])]['relmse_denoised']:.5f}"
                  f" | {' | '.join(cells)} |\n")
    avg = {p: sum(v) / len(v) for p, v in red.items()}
    case_mean = lambda p, k: (sum(means[(c, p)][k] for c in cases) / len(cases)
                              if all(means[(c, p)][k] != "" for c in cases) else "")
    md.append("\n| preset | mean reduction | fraction of paper's kept "
              "| geo-mean corrected/denoised | worst case | cases worse | back to denoised "
              "| mean wall s | mean CPU s | paper wall / this wall |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n")
    for p in presets:
        ratios = [means[(c, p)]["rel_to_denoised"] for c in cases]
        worst = max(zip(ratios, cases))
        # Only meaningful where paper gains on average (else see the targets table).
        kept = f"{avg[p] / avg['paper']:.2f}" if avg.get("paper", 0) > 0 else ""
        secs = case_mean(p, "seconds")
        ratio = f"{case_mean('paper', 'seconds') / secs:.1f}×" if "paper" in presets else ""
        share = case_mean(p, "denoised_share")  # "" for runs from before the safety net
        share = "" if share == "" else f"{100 * share:.0f} %"
        md.append(f"| {p} | {100 * avg[p]:.1f} % | {kept} "
                  f"| {geometric_mean(ratios):.3f} "
                  f"| {worst[0]:.3f} ({' '.join(x for x in worst[1] if x != '-')}) "
                  f"| {sum(r > 1.0 for r in ratios)} of {len(ratios)} "
                  f"| {share} "
                  f"| {secs:.2f} | {fmt(case_mean(p, 'cpu_seconds'), '.2f')} | {ratio} |\n")
    md.append(targets(means, cases, presets))
    return "".join(md)


def targets(means, cases, presets):
    """Markdown: issue 22's targets on these cases, each with what it measured."""
    if "paper" not in presets:
        return ""
    ratio = lambda c, p: means[(c, p)]["rel_to_denoised"]
    # Cases where paper's gain stands out of its seed noise (mean + 2 SE below the input).
    paper_wins = [c for c in cases if ratio(c, "paper") + 2 * means[(c, "paper")]["se"] < 1.0]
    paper_gains = [c for c in cases if ratio(c, "paper") < 1.0]
    name = lambda c: " ".join(x for x in c if x != "-")
    md = ["\n| target | measured |\n|---|---|\n"]
    for p in ("fast", "balanced", "auto"):
        if p in presets:
            worse = [c for c in cases if ratio(c, p) > 1.0]
            listed = ", ".join(f"{name(c)} {ratio(c, p):.3f}" for c in worse)
            md.append(f"| {p} not worse than the denoised input (seed mean), every case "
                      f"| {len(cases) - len(worse)} of {len(cases)}"
                      + (f"; worse: {listed}" if worse else "") + " |\n")
    if "auto" in presets:
        oidn = [c for c in cases if c[2] == "oidn"]
        if oidn:
            geo = geometric_mean([ratio(c, "auto") for c in oidn])
            md.append(f"| auto geo-mean corrected/denoised ≤ 0.6 on the OIDN cases "
                      f"| {geo:.3f} over {len(oidn)} |\n")
        behind = [c for c in paper_wins if ratio(c, "auto") > ratio(c, "paper")]
        listed = ", ".join(f"{name(c)} {ratio(c, 'auto'):.3f} vs {ratio(c, 'paper'):.3f}"
                           for c in behind)
        md.append(f"| auto ≤ paper where paper beats the input by more than 2 seed SE "
                  f"| {len(paper_wins) - len(behind)} of {len(paper_wins)}"
                  + (f"; behind: {listed}" if behind else "") + " |\n")
    if "fast" in presets and paper_gains:
        gain = lambda p: sum(1.0 - ratio(c, p) for c in paper_gains) / len(paper_gains)
        secs = lambda p: sum(means[(c, p)]["seconds"] for c in cases) / len(cases)
        md.append(f"| fast keeps ≥ half of paper's gain where paper has one, at ≥ 10× its speed "
                  f"| {gain('fast') / gain('paper'):.2f} of it over {len(paper_gains)} cases "
                  f"({100 * gain('fast'):.1f} % against {100 * gain('paper'):.1f} %), "
                  f"{secs('paper') / secs('fast'):.1f}× paper's speed (wall) |\n")
    return "".join(md)


def sweep_summary(rows):
    """Markdown: every configuration's mean over cases of the seed-mean reduction."""
    means = seed_means(rows)
    configs_seen = {}
    for r in sort_rows(rows):
        configs_seen.setdefault(r["config"], r)
    cases = sorted({k[0] for k in means})
    md = ["\n## Every configuration, averaged over cases\n\n"
          "| config | cases | seeds | mean reduction | mean corrected/denoised | mean wall s "
          "| mean CPU s |\n|---|---|---|---|---|---|---|\n"]
    for config in configs_seen:
        ms = [means[(c, config)] for c in cases if (c, config) in means]
        red = sum(1.0 - m["rel_to_denoised"] for m in ms) / len(ms)
        rat = sum(m["rel_to_denoised"] for m in ms) / len(ms)
        secs = sum(m["seconds"] for m in ms) / len(ms)
        cpu = (sum(m["cpu_seconds"] for m in ms) / len(ms)
               if all(m["cpu_seconds"] != "" for m in ms) else "")
        seeds = sorted({s for m in ms for s in m["seeds"]})
        md.append(f"| {config} | {len(ms)} | {' '.join(map(str, seeds))} | {100 * red:.1f} % "
                  f"| {rat:.3f} | {secs:.2f} | {fmt(cpu, '.2f')} |\n")
    return "".join(md)


def write_outputs(rows, out, args):
    rows = sort_rows(rows)
    with open(out / "trade.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    with open(out / "trade.md", "w") as f:
        f.write(f"# sspc trade study\n\n`{' '.join(sys.argv)}` — {cpu_name()}, "
                f"{os.cpu_count()} logical cores, threads={args.threads or 'all'}, "
                f"seeds={' '.join(map(str, sorted({int(r['seed']) for r in rows})))}"
                + (f"; merged with {args.merge}" if args.merge else "") + "\n")
        f.write(preset_summary(rows))
        f.write(sweep_summary(rows))
        if any(loaded(r) for r in rows):
            f.write("\n† timed on a busy machine (1-minute load above the core count + 1, or the "
                    "row's note): its wall seconds are not comparable with the others'.\n")
        f.write("\n## Every run\n\n"
                "| scene | budget | denoiser | config | seed | s | CPU s | peak MiB "
                "| MiB before correct | relMSE noisy "
                "| relMSE denoised | relMSE corrected | corrected/denoised |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            same = f" (= {r['same_as']} run)" if r.get("same_as") else ""
            same += " †" if loaded(r) else ""
            f.write(f"| {r['scene']} | {r['budget']} | {r['denoiser']} | {r['config']}{same} "
                    f"| {r['seed']} | {r['seconds']:.2f} | {fmt(r['cpu_seconds'], '.2f')} "
                    f"| {r['peak_mib']:.0f} | {r['loaded_mib']:.0f} "
                    f"| {r['relmse_noisy']:.5f} "
                    f"| {r['relmse_denoised']:.5f} | {r['relmse_corrected']:.5f} "
                    f"| {r['rel_to_denoised']:.3f} |\n")
    plot(rows, out / "trade.png")


def plot(rows, path):
    """relMSE ratio against seconds, one point per case and configuration (seed means); one
    panel per set (tuning, validation); a preset's point names the share of the frame the
    safety net gave back to the denoised input."""
    means = seed_means(rows)
    rows = [dict(m["row"], seconds=m["seconds"], rel_to_denoised=m["rel_to_denoised"],
                 denoised_share=m["denoised_share"], loaded=m["loaded"], n=m["n"])
            for m in means.values()]
    mixed = len({r["loaded"] for r in rows}) > 1  # some runs timed on a busy machine
    splits = [s for s in ("tuning", "validation") if any(r["split"] == s for r in rows)]
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    fig, axes = plt.subplots(1, len(splits), figsize=(11 * len(splits), 6.5), squeeze=False)
    for ax, split in zip(axes[0], splits):
        part = [r for r in rows if r["split"] == split]
        plot_split(ax, part, mixed, plt, matplotlib)
        low, high = min(r["n"] for r in part), max(r["n"] for r in part)
        seeds = f"{low}" if low == high else f"{low}–{high}"
        ax.set_title(f"{split} scenes: speed-accuracy trade (lower is better; dashed = "
                     "denoised input)" + (f"\nmeans over {seeds} seeds" if high > 1 else ""),
                     fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def plot_split(ax, rows, mixed, plt, matplotlib):
    markers = {"fast": "o", "balanced": "s", "auto": "D", "paper": "*"}
    cases = sorted({(r["scene"], r["budget"], r["denoiser"]) for r in rows})
    for i, case in enumerate(cases):
        color = plt.get_cmap("tab20")(i % 20)
        name = " ".join(c for c in case if c != "-")
        mine = [r for r in rows if (r["scene"], r["budget"], r["denoiser"]) == case]
        for kind, style in (("epochs", "-"), ("window", ":")):
            sweep = sorted((r for r in mine if r["kind"] == kind), key=lambda r: r["seconds"])
            if mixed:  # a busy machine's times are not comparable: those points stand alone
                for r in (r for r in sweep if r["loaded"]):
                    ax.plot(r["seconds"], r["rel_to_denoised"], marker="o", color=color,
                            markerfacecolor="none", markersize=6, linestyle="none")
                    ax.annotate(f"{r['epochs']}" if kind == "epochs" else f"w{r['window']}",
                                (r["seconds"], r["rel_to_denoised"]), fontsize=6, color=color,
                                xytext=(3, 2), textcoords="offset points")
                sweep = [r for r in sweep if not r["loaded"]]
            if sweep:
                ax.plot([r["seconds"] for r in sweep], [r["rel_to_denoised"] for r in sweep],
                        style, marker=".", color=color, label=name if kind == "epochs" else None)
                for r in sweep:
                    ax.annotate(f"{r['epochs']}" if kind == "epochs" else f"w{r['window']}",
                                (r["seconds"], r["rel_to_denoised"]),
                                fontsize=6, color=color, xytext=(2, -7),
                                textcoords="offset points")
        named = any(r["kind"] == "epochs" for r in mine)  # else name the case once here
        for r in (r for r in mine if r["kind"] == "preset"):
            ax.plot(r["seconds"], r["rel_to_denoised"], markers.get(r["preset"], "D"),
                    color=color, markersize=10 if r["preset"] == "paper" else 7,
                    markeredgecolor="black", linestyle="none",
                    label=None if named else name)
            named = True
            share = r["denoised_share"]
            label = r["preset"] + ("" if share in ("", 0.0) else f" ({100 * share:.0f} % back)")
            ax.annotate(label, (r["seconds"], r["rel_to_denoised"]), fontsize=8,
                        xytext=(5, 4), textcoords="offset points")
    ax.plot([], [], "-", color="grey", label="epoch sweep (N = epochs)")
    ax.plot([], [], ":", color="grey", label="window sweep (wN)")
    shown = {r["preset"] for r in rows if r["kind"] == "preset"}
    for p, m in ((p, m) for p, m in markers.items() if p in shown):  # one entry per preset
        ax.plot([], [], m, color="grey", markeredgecolor="black", label=f"preset {p}")
    if mixed:
        ax.plot([], [], "o", color="grey", markerfacecolor="none",
                label="timed on a busy machine\n(x not comparable)")
    ax.axhline(1.0, color="grey", linewidth=0.8, linestyle="--")
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1, 2, 5)))
    ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("wall time of sspc.correct [s] (log)")
    ratios = [r["rel_to_denoised"] for r in rows]
    wide = max(ratios) > 10 * min(ratios)  # a preset far above its input: keep the rest apart
    if wide:
        ax.set_yscale("log")
    ax.set_ylabel("relMSE corrected / relMSE denoised" + (" (log)" if wide else ""))
    ax.text(0.99, 0.01, "points: epochs (solid), window wN (dotted); peak RSS in trade.md",
            transform=ax.transAxes, ha="right", fontsize=6, color="grey")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)


def cpu_name():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def int_list(text):
    return [int(x) for x in text.replace(",", " ").split()]


def preset_list(text):
    names = text.replace(",", " ").split()
    for n in names:
        if n not in PRESETS:
            raise argparse.ArgumentTypeError(f"unknown preset {n!r} (known: {' '.join(PRESETS)})")
    return names


def paper_options():
    """The paper preset's epochs and window, from the engine."""
    import sspc
    o = sspc.Options(preset="paper")
    return {"epochs": o.epochs, "window": o.window}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", nargs="+", default=[str(REPO / "examples" / "data")],
                    help="data folders (e.g. ../shared/data and a validation set)")
    ap.add_argument("--out", default=str(REPO / "benchmarks" / "trade_out"))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seeds", type=int_list, help='several seeds, e.g. "0 1 2" (overrides --seed)')
    ap.add_argument("--presets", type=preset_list, default=list(PRESETS),
                    help='presets to run (default "fast balanced paper"; "" for none)')
    ap.add_argument("--merge", help="an earlier trade.csv to merge the new runs into (a new "
                    "run replaces an old one of the same case, configuration and seed)")
    ap.add_argument("--resume", action="store_true",
                    help="with --merge: run only what the merged CSV lacks (an interrupted "
                    "study goes on where it stopped)")
    ap.add_argument("--cases", nargs="+", metavar="PATTERN",
                    help='only cases whose scene/budget/denoiser matches a pattern, e.g. '
                    '"fence/128spp/*" (shell globs; "-" for a budget or denoiser the files do '
                    'not name)')
    ap.add_argument("--threads", type=int, default=0, help="0 = all cores")
    ap.add_argument("--quick", action="store_true", help="presets only, no sweeps")
    ap.add_argument("--epochs", type=int_list, default=[1, 2, 5, 10, 20, 40])
    ap.add_argument("--windows", type=int_list, default=[7, 11, 15, 19])
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: rewrite trade.md/csv/png in --out from the --merge CSV")
    ap.add_argument("--one", help=argparse.SUPPRESS)  # child mode: a JSON job
    args = ap.parse_args()
    if args.one:
        return run_one(json.loads(args.one))

    cases = [c for d in args.data for c in find_cases(d)]
    if not cases:
        sys.exit(f"trade: no <scene>[_<spp>spp]_{{A,B}}.exr + <scene>_ref.exr in "
                 f"{' '.join(args.data)}")
    if args.cases:
        cases = select_cases(cases, args.cases, args.data)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = args.seeds if args.seeds else [args.seed]
    if args.report_only:
        if not args.merge:
            sys.exit("trade: --report-only needs --merge CSV")
        write_outputs(read_csv(args.merge), out, args)
        return print(f"trade: wrote {out / 'trade.md'}, {out / 'trade.csv'}, {out / 'trade.png'}")
    jobs = [(c, k, s) for c in cases for k in configs(args) for s in seeds]
    if not jobs:
        sys.exit("trade: nothing to run (no presets, epochs or windows)")
    print(f"trade: {len(cases)} case(s) x {len(jobs) // len(cases) // len(seeds)} "
          f"configuration(s) x {len(seeds)} seed(s) -> {out}", flush=True)
    old = read_csv(args.merge) if args.merge else []
    if old:
        print(f"trade: merged with {len(old)} rows of {args.merge}", flush=True)
    if args.resume:
        if not args.merge:
            sys.exit("trade: --resume needs --merge CSV (the interrupted study's trade.csv)")
        done = {run_key(r) for r in old}
        jobs = [(c, k, s) for c, k, s in jobs if (c[:3], k[1], s) not in done]
        print(f"trade: --resume: {len(jobs)} run(s) left", flush=True)
    rows = []

    def merged():
        new = {run_key(r) for r in rows}
        return [r for r in old if run_key(r) not in new] + rows

    paper = paper_options()
    for n, (case, (kind, label, preset, over), seed) in enumerate(jobs, 1):
        scene, budget, den, a, b, ref = case
        layout = case_layout(case)
        if preset == "paper" and kind != "preset" and all(paper[k] == v for k, v in over.items()):
            same = [r for r in merged() if (r["scene"], r["budget"], r["denoiser"], r["config"],
                                            int(r["seed"])) == (scene, budget, den, "paper", seed)]
            if same:
                rows.append(dict(same[-1], kind=kind, config=label, same_as="paper"))
                print(f"[{n}/{len(jobs)}] {scene} {budget} {den} {label} seed {seed}: "
                      "the paper preset's run (same options)", flush=True)
                write_outputs(merged(), out, args)
                continue
        over = dict(over, seed=seed, threads=args.threads)
        job = {"a": a, "b": b, "ref": ref, "noisy": layout["noisy"],
               "denoised": layout["denoised"], "preset": preset, "overrides": over}
        proc = subprocess.run([sys.executable, __file__, "--one", json.dumps(job)],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            sys.exit(f"trade: {scene} {budget} {label} failed:\n{proc.stderr}")
        res = json.loads(proc.stdout.strip().splitlines()[-1])
        row = {"split": layout["split"], "scene": scene, "budget": budget, "denoiser": den,
               "kind": kind, "config": label,
               "preset": preset, "seed": seed, "same_as": "", "note": "", **res,
               "rel_to_denoised": res["relmse_corrected"] / res["relmse_denoised"]}
        rows.append(row)
        print(f"[{n}/{len(jobs)}] {scene} {budget} {den} {label} seed {seed}: "
              f"{res['seconds']:.2f} s (CPU {res['cpu_seconds']:.2f} s), "
              f"{res['peak_mib']:.0f} MiB, relMSE {res['relmse_corrected']:.5f} "
              f"(denoised {res['relmse_denoised']:.5f}, noisy {res['relmse_noisy']:.5f}, "
              f"x{row['rel_to_denoised']:.3f})", flush=True)
        write_outputs(merged(), out, args)  # partial results survive an interrupted run
    print(f"trade: wrote {out / 'trade.md'}, {out / 'trade.csv'}, {out / 'trade.png'}")


if __name__ == "__main__":
    main()
