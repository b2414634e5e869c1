#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Traces the paper preset step by step against an independent PyTorch implementation.

The PyTorch side is written from docs/METHOD.md alone (nothing of core/ is used):
patches on the stride-64 grid read through the mirror rule, the network with autograd, the
combination g of setting D with its analytic backward (checked by --self-check), the loss
against the other half, Keras' Adam, one warm-up step and 20 epochs, inference on the whole
frame. It starts from sspc's initial weights and visits sspc's patches in sspc's order (the
SplitMix64 streams of core/src/random.hpp and core/src/model_training.cpp are replayed here),
so with the same seed the two runs must agree loss for loss; any difference in the method
shows up as a gap from the step where it first matters. The seed is then the only thing the
two implementations do not share with the official algorithm's PyTorch port of TARGETS.md.

Needs python3-torch (a Debian package, not installed by scripts/install_deps.sh: this is a
study, not a test). The whole frame takes about 2.5 minutes per case on 2 cores (sspc: 14 s).

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/pytorch_trace.py --data ../shared/data \\
        --cases cornell/32spp/-
    PYTHONPATH=build/python /usr/bin/python3 benchmarks/pytorch_trace.py --self-check

Cases are named scene/budget/denoiser as in trade.csv (denoiser "-" = the bilateral blur of
the seed files). Writes pytorch_trace.md into --out.
"""
import argparse
import importlib.machinery
import math
import sys
import time
from pathlib import Path

import numpy as np

try:
    import torch
except ImportError:
    sys.exit("pytorch_trace: needs PyTorch for /usr/bin/python3 (apt-get install python3-torch)")

HERE = Path(__file__).resolve().parent
trade = importlib.machinery.SourceFileLoader("trade", str(HERE / "trade.py")).load_module()
LAYERS = ["Composite.Combined", "ViewLayer.Combined", "ViewLayer.Denoising Albedo",
          "ViewLayer.Denoising Normal", "ViewLayer.AO"]
PATCH, STRIDE, BATCH, WINDOW = 128, 64, 16, 19
R = WINDOW // 2
MASK64 = (1 << 64) - 1


class SplitMix64:
    """core/src/random.hpp, bit for bit."""

    def __init__(self, seed):
        self.state = seed & MASK64

    def next(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
        return z ^ (z >> 31)

    def uniform(self):
        return (self.next() >> 11) * 2.0 ** -53

    def below(self, n):
        return ((self.next() >> 32) * n) >> 32


def mirror(i, n):
    """METHOD.md's border rule: -1 -> 0, n -> n-1, period 2n."""
    r = np.mod(i, 2 * n)
    return np.where(r >= n, 2 * n - 1 - r, r)


class Half:
    """One half's buffers as CHW tensors over the square [lo, hi)² of image coordinates,
    filled through the mirror rule, so that every patch and window is a plain slice."""

    def __init__(self, passes, lo, hi):
        y = np.maximum(passes["ViewLayer.Combined"], 0)
        z = np.maximum(passes["Composite.Combined"], 0)
        height, width = y.shape[:2]
        rows, cols = mirror(np.arange(lo, hi), height), mirror(np.arange(lo, hi), width)
        extend = lambda img: torch.from_numpy(
            np.ascontiguousarray(img[rows][:, cols].transpose(2, 0, 1)))
        self.lo = lo
        self.y, self.z = extend(y), extend(z)
        self.albedo = extend(passes["ViewLayer.Denoising Albedo"])
        self.visibility = extend(passes["ViewLayer.AO"][:, :, :1])
        self.normal = extend(passes["ViewLayer.Denoising Normal"])
        # METHOD.md's network input order: y, albedo, visibility, normal, z.
        self.network_input = torch.cat([self.y, self.albedo, self.visibility, self.normal,
                                        self.z])

    def crop(self, t, x, y, size_x, size_y):
        return t[:, y - self.lo:y - self.lo + size_y, x - self.lo:x - self.lo + size_x]

    def windows(self, corners, size_x, size_y):
        """Per buffer, the batch of regions around the size_x×size_y patches at `corners`,
        widened by the window's reach R on every side."""
        grab = lambda t: torch.stack([self.crop(t, x - R, y - R, size_x + 2 * R, size_y + 2 * R)
                                      for x, y in corners])
        return [grab(t) for t in (self.y, self.z, self.albedo, self.visibility, self.normal)]


def offset_view(t, dy, dx, h, w):
    """The h×w pixels at offset (dy, dx) from the centres of a batch widened by R."""
    return t[:, :, R + dy:R + dy + h, R + dx:R + dx + w]


def neighbour_terms(buffers, dy, dx, slope):
    """For offset (dy, dx): the weight exponent's five distances (albedo, normal,
    visibility, log colour, log denoised), the differences to the centre of z, albedo and
    normal (the slopes' order), and the term y_i - slopes * differences."""
    h, w = slope.shape[-2:]
    diff = lambda t: offset_view(t, dy, dx, h, w) - offset_view(t, 0, 0, h, w)
    y = buffers[0]
    d_y, d_z, d_a, d_v, d_n = (diff(t) for t in buffers)  # buffers: y, z, albedo, vis., normal
    sq = lambda d: (d * d).sum(1, keepdim=True)
    distances = [sq(d_a), sq(d_n), d_v * d_v, torch.log1p(sq(d_y)), torch.log1p(sq(d_z))]
    term = offset_view(y, dy, dx, h, w) - slope[:, 0:3] * d_z - slope[:, 3:6] * d_a - \
        slope[:, 6:9] * d_n
    return distances, (d_z, d_a, d_n), term


def neighbour_weight(band, distances):
    return torch.exp(-sum(band[:, k:k + 1] * distances[k] for k in range(5)))


OFFSETS = [(dy, dx) for dy in range(-R, R + 1) for dx in range(-R, R + 1)]


class Combination(torch.autograd.Function):
    """g of setting D (METHOD.md) with the analytic backward: a loop over the window's
    offsets, so memory stays that of a few images (autograd would keep every offset's)."""

    @staticmethod
    def forward(ctx, slope, band, centre_weight, *buffers):
        num = torch.zeros_like(slope[:, 0:3])
        weight_sum = torch.zeros_like(centre_weight)
        for dy, dx in OFFSETS:
            distances, _, term = neighbour_terms(buffers, dy, dx, slope)
            w = centre_weight if (dy, dx) == (0, 0) else neighbour_weight(band, distances)
            num += w * term
            weight_sum += w
        inv = 1.0 / torch.clamp(weight_sum, min=1e-5)
        g = num * inv
        ctx.save_for_backward(slope, band, g, inv, *buffers)
        return g

    @staticmethod
    def backward(ctx, grad_g):
        slope, band, g, inv, *buffers = ctx.saved_tensors
        grad_slope = torch.zeros_like(slope)
        grad_band = torch.zeros_like(band)
        for dy, dx in OFFSETS:
            if (dy, dx) == (0, 0):
                continue  # the centre has no differences; its weight's gradient is below
            distances, differences, term = neighbour_terms(buffers, dy, dx, slope)
            w = neighbour_weight(band, distances)
            for k, d in enumerate(differences):  # d g / d slope = -sum_i w_i d_i / sum w
                grad_slope[:, 3 * k:3 * k + 3] -= w * d
            # d g / d w_i = (term_i - g) / sum w, and d w_i / d band_k = -w_i distance_k
            along = (grad_g * (term - g)).sum(1, keepdim=True) * w
            for k in range(5):
                grad_band[:, k:k + 1] -= along * distances[k]
        y_centre = offset_view(buffers[0], 0, 0, *slope.shape[-2:])
        grad_centre = (grad_g * (y_centre - g)).sum(1, keepdim=True) * inv
        grad_slope *= grad_g.repeat(1, 3, 1, 1) * inv
        return (grad_slope, grad_band * inv, grad_centre) + (None,) * len(buffers)


class Network(torch.nn.Module):
    """The paper's network, initialised with sspc's Glorot-uniform draws (OIHW order)."""

    def __init__(self, seed, inputs=13, outputs=15, hidden_layers=8, width=16):
        super().__init__()
        rng = SplitMix64(seed)
        self.convs = torch.nn.ModuleList()
        for layer in range(hidden_layers + 1):
            n_in = inputs if layer == 0 else width
            n_out = outputs if layer == hidden_layers else width
            conv = torch.nn.Conv2d(n_in, n_out, 3, padding=1)
            limit = math.sqrt(6.0 / (9.0 * (n_in + n_out)))
            w = [np.float32((2.0 * rng.uniform() - 1.0) * limit) for _ in range(n_out * n_in * 9)]
            with torch.no_grad():
                conv.weight.copy_(torch.tensor(w).reshape(n_out, n_in, 3, 3))
                conv.bias.zero_()
            self.convs.append(conv)

    def forward(self, x):
        for conv in self.convs[:-1]:
            x = torch.relu(conv(x))
        raw = self.convs[-1](x)
        softplus = torch.nn.functional.softplus
        return (torch.tanh(raw[:, 0:9]), 1.0 / (softplus(raw[:, 9:14]) ** 2 + 1e-4),
                softplus(raw[:, 14:15]) + 1e-4)


class KerasAdam:
    """lr_t = lr sqrt(1 - b2^t) / (1 - b1^t); p -= lr_t m / (sqrt(v) + 1e-7)."""

    def __init__(self, params, lr):
        self.params, self.lr, self.t = list(params), lr, 0
        self.m = [torch.zeros_like(p) for p in self.params]
        self.v = [torch.zeros_like(p) for p in self.params]

    def step(self):
        self.t += 1
        lr_t = self.lr * math.sqrt(1 - 0.999 ** self.t) / (1 - 0.9 ** self.t)
        with torch.no_grad():
            for p, m, v in zip(self.params, self.m, self.v):
                m.mul_(0.9).add_(p.grad, alpha=0.1)
                v.mul_(0.999).addcmul_(p.grad, p.grad, value=0.001)
                p.sub_(lr_t * m / (v.sqrt() + 1e-7))


def train_and_correct(A, B, seed, epochs, log, timings=None):
    """METHOD.md's training and inference; returns (output HxWx3, loss per epoch, warm-up).
    `timings`, a dict if given, receives the seconds of "setup", "training" and "inference"."""
    timings = {} if timings is None else timings
    setup_start = time.time()
    height, width = A["ViewLayer.Combined"].shape[:2]
    nx, ny = -(-width // STRIDE), -(-height // STRIDE)
    sx, sy = int((width - nx * STRIDE) / 2), int((height - ny * STRIDE) / 2)  # C division
    corners = [(sx + STRIDE * (i % nx), sy + STRIDE * (i // nx)) for i in range(nx * ny)]
    lo = min(sx, sy) - R
    hi = max(corners[-1][0] + PATCH, corners[-1][1] + PATCH, width, height) + R
    halves = Half(A, lo, hi), Half(B, lo, hi)
    ya, yb = (np.maximum(p["ViewLayer.Combined"], 0).astype(np.float64) for p in (A, B))
    network = Network(seed)
    adam = KerasAdam(network.parameters(), 0.01 * math.sqrt(np.mean((ya - yb) ** 2 / 4)))

    def step(batch):
        at = [corners[i] for i in batch]
        loss = 0.0
        for half, other in (halves, halves[::-1]):
            inputs = torch.stack([half.crop(half.network_input, x, y, PATCH, PATCH)
                                  for x, y in at])
            g = Combination.apply(*network(inputs), *half.windows(at, PATCH, PATCH))
            target = torch.stack([other.crop(other.y, x, y, PATCH, PATCH) for x, y in at])
            z_other = torch.stack([other.crop(other.z, x, y, PATCH, PATCH) for x, y in at])
            loss = loss + 0.5 * ((g - target) ** 2 / (z_other.mean(1, keepdim=True) ** 2 +
                                                      1e-2)).mean()
        network.zero_grad()
        loss.backward()
        adam.step()
        return float(loss)

    rng = SplitMix64(seed ^ 0x5EEDC0FFEE)  # model_training.cpp's batch stream
    start = time.time()
    timings["setup"] = start - setup_start
    warmup = step([rng.below(len(corners)) for _ in range(BATCH)])
    losses = []
    for epoch in range(epochs):
        order = list(range(len(corners)))
        for i in range(len(order) - 1, 0, -1):  # Fisher-Yates, as sspc draws it
            j = rng.below(i + 1)
            order[i], order[j] = order[j], order[i]
        steps = [step(order[s:s + BATCH]) for s in range(0, len(order), BATCH)]
        losses.append(sum(steps) / len(steps))
        log(f"  epoch {epoch + 1}: loss {losses[-1]:.7f} ({time.time() - start:.0f} s)")
    timings["training"] = time.time() - start
    with torch.no_grad():
        corrected = []
        for half in halves:
            inputs = half.crop(half.network_input, 0, 0, width, height)[None]
            windows = half.windows([(0, 0)], width, height)
            corrected.append(Combination.apply(*network(inputs), *windows)[0])
        out = torch.clamp(0.5 * (corrected[0] + corrected[1]), min=0)
    timings["inference"] = time.time() - start - timings["training"]
    return out.numpy().transpose(1, 2, 0), losses, warmup


def self_check():
    """The combination's backward against finite differences, in double precision."""
    torch.manual_seed(0)
    size = 3
    buffers = [torch.rand(1, c, size + 2 * R, size + 2 * R, dtype=torch.float64)
               for c in (3, 3, 3, 1, 3)]
    params = ((torch.rand(1, 9, size, size, dtype=torch.float64) - 0.5).requires_grad_(),
              (3 * torch.rand(1, 5, size, size, dtype=torch.float64)).requires_grad_(),
              (0.1 + torch.rand(1, 1, size, size, dtype=torch.float64)).requires_grad_())
    ok = torch.autograd.gradcheck(lambda s, b, c: Combination.apply(s, b, c, *buffers), params,
                                  eps=1e-6, atol=1e-6)
    print("combination backward vs finite differences:", "ok" if ok else "FAILED")
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", default=str(HERE.parent / "examples" / "data"))
    ap.add_argument("--cases", nargs="*", help="scene/budget/denoiser, e.g. cornell/32spp/nfor")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--epochs", type=int, default=20)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=str(HERE / "pytorch_trace_out"))
    ap.add_argument("--self-check", action="store_true", help="check the port's backward only")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    if args.self_check:
        sys.exit(0 if self_check() else 1)
    import sspc
    cases = [c for c in trade.find_cases(args.data)
             if not args.cases or "/".join(c[:3]) in args.cases]
    if not cases:
        sys.exit(f"pytorch_trace: no case of {args.data} matches {args.cases}")
    lines = ["| case | step | sspc loss | PyTorch loss | relative gap |", "|---|---|---|---|---|"]
    summary = ["| case | seed | sspc relMSE | PyTorch relMSE | max abs. output gap | "
               "sspc (s) | PyTorch (s) |", "|---|---|---|---|---|---|---|"]
    for scene, budget, den, a, b, ref in cases:
        name = f"{scene}/{budget}/{den}"
        print(name, flush=True)
        A, B = trade.load_passes(a, LAYERS), trade.load_passes(b, LAYERS)
        ref = trade.load_passes(ref, ["ViewLayer.Combined"])["ViewLayer.Combined"]
        features = {f"{k}_{h}": P[layer] for h, P in (("a", A), ("b", B))
                    for k, layer in (("albedo", LAYERS[2]), ("normal", LAYERS[3]),
                                     ("visibility", LAYERS[4]))}
        t0 = time.time()
        ours, report = sspc.correct(A["ViewLayer.Combined"], B["ViewLayer.Combined"],
                                    A["Composite.Combined"], B["Composite.Combined"],
                                    preset="paper", seed=args.seed, epochs=args.epochs,
                                    threads=args.threads, **features)
        t1 = time.time()
        port, losses, warmup = train_and_correct(A, B, args.seed, args.epochs,
                                                 lambda s: print(s, flush=True))
        t2 = time.time()
        steps = [("warm-up", report["warmup_loss"], warmup)] + [
            (f"epoch {e + 1}", l, p) for e, (l, p) in enumerate(zip(report["loss_per_epoch"],
                                                                    losses))]
        for label, l, p in steps:
            lines.append(f"| {name} | {label} | {l:.7f} | {p:.7f} | {abs(l - p) / p:.1e} |")
        rel = sspc.metrics.relmse
        summary.append(f"| {name} | {args.seed} | {rel(ours, ref):.6f} | {rel(port, ref):.6f} "
                       f"| {np.abs(ours - port).max():.1e} | {t1 - t0:.1f} | {t2 - t1:.0f} |")
        print(summary[-1], flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "pytorch_trace.md").write_text("\n".join(summary + [""] + lines) + "\n")
    print("\n".join(summary))
    print(f"wrote {out / 'pytorch_trace.md'}")


if __name__ == "__main__":
    main()
