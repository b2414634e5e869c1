#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The safety net's constants: variants of it applied to the same corrected halves.

For each scene and budget of ../shared/data and each denoiser (the seed files' bilateral
Composite, NFOR, and OIDN as Cycles runs it: sspc.oidn.denoise), one preset corrects the frame
with the safety net off (halves=True: g_A, g_B); then variants of the net, re-implemented here
in NumPy after core/src/error_estimate.cpp, blend those halves with the denoised ones, and each
result is measured against the reference (relMSE over the denoised input's):

    none        no net
    plain       the net per 16² tile against the other half's noisy image as it is
    capN        that image capped at N (d + 0.1), d the 5x5 box mean of the denoised brightness
    capN+fK     and the whole frame back to the denoised image unless the uncapped-by-tiles
                correction's estimated gain is more than K standard errors (the engine: cap4+f1)

Runs in the project's .venv (pyoidn); the corrected halves are kept in --cache (one .npz per
case) so that variants can be tried again without training:

    PYTHONPATH=build/python .venv/bin/python benchmarks/safety_net_study.py \\
        --data ../shared/data [--preset auto] [--cache /tmp/safety_net_cache]
"""

import argparse
import glob
import os
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import trade  # noqa: E402  (the EXR reader and the case finder)

LAYERS = ["ViewLayer.Combined", "ViewLayer.Denoising Albedo", "ViewLayer.Denoising Normal",
          "ViewLayer.AO", "Composite.Combined"]
VARIANTS = [("none", None), ("plain", dict(cap=None)), ("cap2", dict(cap=2)),
            ("cap4", dict(cap=4)), ("cap8", dict(cap=8)), ("cap4+f0", dict(cap=4, frame=0)),
            ("cap4+f1", dict(cap=4, frame=1)), ("cap4+f2", dict(cap=4, frame=2))]


def dump_case(preset, scene, budget, denoiser, path, data):
    """Corrects one case with the net off and saves y, z, g and the reference."""
    import sspc
    import sspc.oidn
    stem = os.path.join(data, scene, "%s_%s" % (scene, budget))
    A, B = (trade.load_passes(stem + s, LAYERS) for s in ("_A.exr", "_B.exr"))
    ref = trade.load_passes(os.path.join(data, scene, scene + "_ref.exr"),
                            ["ViewLayer.Combined"])["ViewLayer.Combined"]
    if denoiser == "oidn":
        z = [sspc.oidn.denoise(h["ViewLayer.Combined"], h["ViewLayer.Denoising Albedo"],
                               h["ViewLayer.Denoising Normal"]) for h in (A, B)]
    elif denoiser == "bilateral":
        z = [h["Composite.Combined"] for h in (A, B)]
    else:
        z = [next(iter(trade.load_passes(stem + s, ["Composite.Combined"]).values()))
             for s in ("_A_nfor.exr", "_B_nfor.exr")]
    z = [np.ascontiguousarray(x[..., :3], dtype=np.float32) for x in z]
    kw = {}
    for key, layer in (("albedo", "ViewLayer.Denoising Albedo"),
                       ("normal", "ViewLayer.Denoising Normal"), ("visibility", "ViewLayer.AO")):
        kw[key + "_a"], kw[key + "_b"] = A[layer], B[layer]
    _, _, (ga, gb) = sspc.correct(A["ViewLayer.Combined"], B["ViewLayer.Combined"], z[0], z[1],
                                  preset=preset, seed=0, safety_net=False, halves=True, **kw)
    np.savez(path, ya=A["ViewLayer.Combined"][..., :3], yb=B["ViewLayer.Combined"][..., :3],
             za=z[0], zb=z[1], ga=ga, gb=gb, ref=ref[..., :3])


def box5(m):
    p = np.pad(m, 2, mode="edge")
    h, w = m.shape
    rows = sum(p[:, 2 + dx:2 + dx + w] for dx in range(-2, 3))
    return sum(rows[2 + dy:2 + dy + h, :] for dy in range(-2, 3)) / 25.0


def relmse(x, ref):
    m = ref.mean(-1, keepdims=True)
    return float(((x - ref) ** 2 / (m * m + 1e-2)).mean())


def net(d, cap=None, frame=None, tile=16):
    """The blended output of variant (cap, frame) and the share of tiles given back."""
    ya, yb, za, zb, ga, gb = (d[n].astype(np.float64) for n in ("ya", "yb", "za", "zb", "ga",
                                                                "gb"))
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
    out = np.zeros_like(ga)
    back = []
    H, W = dd.shape
    for y0 in range(0, H, tile):
        for x0 in range(0, W, tile):
            s = np.s_[y0:y0 + tile, x0:x0 + tile]
            num = sum(((yo[s] - z[s]) * (g[s] - z[s]) * w[s]).sum() for g, z, yo, _ in halves)
            den = sum(((g[s] - z[s]) ** 2 * w[s]).sum() for g, z, yo, _ in halves)
            a = float(np.clip(num / den, 0, 1)) if den > 0 else 1.0
            back.append(a < 0.5)
            for g, z, _, _ in halves:
                out[s] += 0.5 * (z[s] + a * (g[s] - z[s]))
    return np.maximum(out, 0), float(np.mean(back))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--preset", default="auto")
    ap.add_argument("--cache", default="/tmp/safety_net_cache")
    args = ap.parse_args()
    os.makedirs(args.cache, exist_ok=True)
    frames = sorted({(c[0], c[1]) for c in trade.find_cases(args.data)})
    for scene, budget in frames:
        for denoiser in ("bilateral", "nfor", "oidn"):
            name = "%s_%s_%s_%s.npz" % (args.preset, scene, budget, denoiser)
            path = os.path.join(args.cache, name)
            if not os.path.isfile(path):
                dump_case(args.preset, scene, budget, denoiser, path, args.data)
    names = [v[0] for v in VARIANTS]
    print("| case | denoised relMSE | " + " | ".join(names) + " |")
    print("|---|---|" + "---|" * len(names))
    ratios = {n: [] for n in names}
    for path in sorted(glob.glob(os.path.join(args.cache, args.preset + "_*.npz"))):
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
