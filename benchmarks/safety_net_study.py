#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The safety net's constants: variants of it applied to the same corrected halves.

For each case, one preset corrects the frame with the safety net off (halves=True: g_A, g_B);
then variants of the net, re-implemented here in NumPy after core/src/error_estimate.cpp,
blend those halves with the denoised ones, and each result is measured against the reference
(relMSE over the denoised input's):

    none        no net
    plain       the net per 16² tile against the other half's noisy image as it is
    capN        that image capped at N (d + 0.1), d the 5x5 box mean of the denoised brightness
    capN+fK     and the whole frame back to the denoised image unless the uncapped-by-tiles
                correction's estimated gain is more than K standard errors (the engine: cap4+f1)
    oracleT     each T² tile's blend weight chosen with the reference, the least-squares one
                (oracle1: each pixel's): what no reference-free choice between the correction
                and the denoised image can beat, so a bound on what a better net could give

The cases: on ../shared/data each scene and budget with each denoiser (the seed files'
bilateral Composite, NFOR, and OIDN as Cycles runs it: sspc.oidn.denoise); on a folder of
validation scenes (benchmarks/validation_scenes.py) the cases of their manifests, as
benchmarks/trade.py finds them. --cases takes trade.py's globs (scene/budget/denoiser).

Runs in the project's .venv (pyoidn); the corrected halves are kept in --cache (one .npz per
case) so that variants can be tried again without training:

    PYTHONPATH=build/python .venv/bin/python benchmarks/safety_net_study.py \\
        --data ../shared/data [--preset auto] [--cache /tmp/safety_net_cache] [--cases GLOB...]
"""

import argparse
import os
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import trade  # noqa: E402  (the EXR reader and the case finder)

VARIANTS = [("none", None), ("plain", dict(cap=None)), ("cap2", dict(cap=2)),
            ("cap4", dict(cap=4)), ("cap8", dict(cap=8)), ("cap4+f0", dict(cap=4, frame=0)),
            ("cap4+f1", dict(cap=4, frame=1)), ("cap4+f2", dict(cap=4, frame=2)),
            ("oracle16", dict(oracle=16)), ("oracle8", dict(oracle=8)), ("oracle4", dict(oracle=4)),
            ("oracle1", dict(oracle=1))]


def case_images(case):
    """(A passes, B passes, [z_A, z_B], reference, noisy layer) of one trade.py case; a
    shared-data case named "oidn" is denoised here, as Cycles would."""
    layout = trade.case_layout(case)
    noisy = layout["noisy"]
    layers = [noisy, layout["denoised"]] + list(trade.FEATURE_LAYERS.values())
    A, B = (trade.load_passes(p, layers) for p in (case.a, case.b))
    ref = trade.load_passes(case.ref, ["ViewLayer.Combined"])["ViewLayer.Combined"]
    if case.denoiser == "oidn" and layout["split"] == "tuning":
        import sspc.oidn
        z = [sspc.oidn.denoise(h[noisy], h["ViewLayer.Denoising Albedo"],
                               h["ViewLayer.Denoising Normal"]) for h in (A, B)]
    else:
        z = [h[layout["denoised"]] for h in (A, B)]
    z = [np.ascontiguousarray(x[..., :3], dtype=np.float32) for x in z]
    return A, B, z, ref, noisy


def dump_case(preset, case, path):
    """Corrects one case with the net off and saves y, z, g and the reference."""
    import sspc
    A, B, z, ref, noisy = case_images(case)
    _, _, (ga, gb) = sspc.correct(A[noisy], B[noisy], z[0], z[1], preset=preset, seed=0,
                                  safety_net=False, halves=True, **trade.feature_kwargs(A, B))
    np.savez(path, ya=A[noisy][..., :3], yb=B[noisy][..., :3], za=z[0], zb=z[1], ga=ga, gb=gb,
             ref=ref[..., :3])


def study_cases(data):
    """trade.py's cases, each shared-data frame once more with OIDN as the denoiser."""
    cases = trade.find_cases(data)
    oidn = [c._replace(denoiser="oidn") for c in cases
            if c.denoiser == "-" and trade.case_layout(c)["split"] == "tuning"]
    return sorted(cases + oidn)


def box5(m):
    p = np.pad(m, 2, mode="edge")
    h, w = m.shape
    rows = sum(p[:, 2 + dx:2 + dx + w] for dx in range(-2, 3))
    return sum(rows[2 + dy:2 + dy + h, :] for dy in range(-2, 3)) / 25.0


def tile_sums(m, tile):
    """The sums of m over its tile x tile blocks (the last ones cut by the edges)."""
    rows = np.add.reduceat(m, np.arange(0, m.shape[0], tile), axis=0)
    return np.add.reduceat(rows, np.arange(0, m.shape[1], tile), axis=1)


def least_squares_weight(num, den):
    """num / den clipped to [0, 1]; 1 (the correction) where den is 0."""
    return np.where(den > 0, np.clip(num / np.where(den > 0, den, 1), 0, 1), 1.0)


def per_pixel(a, tile, shape):
    """Each tile's value of a at its pixels, as an H x W x 1 array."""
    return np.repeat(np.repeat(a, tile, 0), tile, 1)[:shape[0], :shape[1], None]


def relmse(x, ref):
    m = ref.mean(-1, keepdims=True)
    return float(((x - ref) ** 2 / (m * m + 1e-2)).mean())


def net(d, cap=None, frame=None, oracle=None, tile=16):
    """The blended output of variant (cap, frame, oracle) and the share of tiles given back."""
    ya, yb, za, zb, ga, gb = (d[n].astype(np.float64) for n in ("ya", "yb", "za", "zb", "ga",
                                                                "gb"))
    if oracle:  # the weight that minimises the output's relMSE, per tile of that size
        ref, g, z = d["ref"].astype(np.float64), (ga + gb) / 2, (za + zb) / 2
        m = ref.mean(-1, keepdims=True)
        w = 1 / (m * m + 1e-2)
        a = least_squares_weight(tile_sums(((ref - z) * (g - z) * w).sum(-1), oracle),
                                 tile_sums(((g - z) ** 2 * w).sum(-1), oracle))
        return np.maximum(z + per_pixel(a, oracle, g.shape) * (g - z), 0), float(np.mean(a < 0.5))
    dd = box5(((za + zb) / 2).mean(-1))
    w = (1 / (3 * (dd * dd + 1e-2)))[..., None]
    if cap:
        limit = (cap * (dd + 0.1))[..., None]
        ya, yb = np.minimum(ya, limit), np.minimum(yb, limit)
    halves = ((ga, za, yb, ya), (gb, zb, ya, yb))  # (g, z, y other, y self)
    if frame is not None:
        gain = sum((w * (g - z) * (2 * yo - g - z)).sum() for g, z, yo, _ in halves)
        variance = sum((2 * w * w * (g - z) ** 2 * (yh - yo) ** 2).sum()
                       for g, z, yo, yh in halves)
        if gain <= frame * np.sqrt(variance):
            return np.maximum((za + zb) / 2, 0), 1.0
    # Each tile's least-squares weight of the correction, from the two halves' sums.
    num = sum(tile_sums(((yo - z) * (g - z) * w).sum(-1), tile) for g, z, yo, _ in halves)
    den = sum(tile_sums(((g - z) ** 2 * w).sum(-1), tile) for g, z, yo, _ in halves)
    a = least_squares_weight(num, den)
    at = per_pixel(a, tile, ga.shape)
    out = sum(0.5 * (z + at * (g - z)) for g, z, _, _ in halves)
    return np.maximum(out, 0), float(np.mean(a < 0.5))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--preset", default="auto")
    ap.add_argument("--cache", default="/tmp/safety_net_cache")
    ap.add_argument("--cases", nargs="+", default=["*"], metavar="GLOB",
                    help="scene/budget/denoiser globs, as benchmarks/trade.py takes them")
    args = ap.parse_args()
    os.makedirs(args.cache, exist_ok=True)
    cases = trade.select_cases(study_cases(args.data), args.cases, [args.data])
    paths = []
    for case in cases:
        name = "%s_%s_%s_%s.npz" % (args.preset, case.scene, case.budget, case.denoiser)
        paths.append(os.path.join(args.cache, name))
        if not os.path.isfile(paths[-1]):
            print("correcting %s %s %s" % case[:3], file=sys.stderr, flush=True)
            dump_case(args.preset, case, paths[-1])
    names = [v[0] for v in VARIANTS]
    print("| case | denoised relMSE | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    ratios = {n: [] for n in names}
    for path in paths:
        d = np.load(path)
        ref = d["ref"].astype(np.float64)
        denoised = relmse((d["za"] + d["zb"]) / 2, ref)
        cells = []
        for name, kw in VARIANTS:
            x = np.maximum((d["ga"] + d["gb"]) / 2, 0) if kw is None else net(d, **kw)[0]
            r = relmse(x, ref) / denoised
            ratios[name].append(r)
            cells.append("%.3f" % r)
        case = Path(path).stem[len(args.preset) + 1:].replace("_", " ")
        print("| %s | %.5f | %s |" % (case, denoised, " | ".join(cells)))
    print("| geometric mean | | %s |" % " | ".join("%.3f" % np.exp(np.mean(np.log(ratios[n])))
                                                   for n in names))
    print("| worst | | %s |" % " | ".join("%.3f" % max(ratios[n]) for n in names))


if __name__ == "__main__":
    main()
