# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared fixtures of the sspc Python tests: tiny options, synthetic frames, the example frame.

Run by ctest (which sets PYTHONPATH to <build>/python, SSPC_CLI and SSPC_EXAMPLE_DATA), or by
hand: PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python
"""

import os
import pathlib
import sys

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]

try:
    import sspc  # noqa: F401
except ImportError:  # a plain `pytest tests/python` from the repository: use build/python
    sys.path.insert(0, str(REPO / "build" / "python"))
    import sspc  # noqa: F401

#: Options small enough that one correction of a 32 x 32 frame takes milliseconds.
TINY = dict(
    epochs=1,
    window=5,
    patch_size=32,
    patch_stride=32,
    hidden_layers=2,
    hidden_width=16,
    batch_size=4,
    threads=1,
)


def make_frame(height=32, width=32, channels=3, seed=0, features=True):
    """A synthetic frame as the keyword arguments of sspc.correct() (C-contiguous float32).

    A smooth reference, two noisy halves of it, their box-blurred "denoised" versions and
    (with `features`) albedo and normal buffers.
    """
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    ref = np.stack(
        [0.5 + 0.4 * np.sin(xx / 5), 0.5 + 0.4 * np.cos(yy / 7), (xx + yy) / (height + width)],
        axis=-1,
    ).astype(np.float32)

    def noisy():
        y = ref * rng.gamma(4.0, 0.25, size=ref.shape).astype(np.float32)
        if channels == 4:
            y = np.concatenate([y, np.ones((height, width, 1), np.float32)], axis=-1)
        return np.ascontiguousarray(y, dtype=np.float32)

    def blurred(y):
        padded = np.pad(y, ((1, 1), (1, 1), (0, 0)), mode="edge")
        out = sum(padded[dy:dy + height, dx:dx + width] for dy in range(3) for dx in range(3))
        return np.ascontiguousarray(out / 9.0, dtype=np.float32)

    ya, yb = noisy(), noisy()
    frame = dict(noisy_a=ya, noisy_b=yb, denoised_a=blurred(ya), denoised_b=blurred(yb))
    if features:
        albedo = np.ascontiguousarray(np.clip(ref * 0.8, 0, 1), dtype=np.float32)
        normal = np.zeros((height, width, 3), np.float32)
        normal[..., 2] = 1.0
        frame.update(albedo_a=albedo, albedo_b=albedo.copy(), normal_a=normal,
                     normal_b=normal.copy())
    return frame


def run(frame, **options):
    """sspc.correct() on `frame` (a make_frame() dict) with TINY options overridden."""
    frame = dict(frame)
    args = [frame.pop(k) for k in ("noisy_a", "noisy_b", "denoised_a", "denoised_b")]
    return sspc.correct(*args, **frame, **{**TINY, **options})


@pytest.fixture
def frame():
    """A 32 x 32 synthetic frame with albedo and normal."""
    return make_frame()


@pytest.fixture(scope="session")
def example_data():
    """The bundled example frame's folder (examples/data)."""
    path = pathlib.Path(os.environ.get("SSPC_EXAMPLE_DATA", REPO / "examples" / "data"))
    if not (path / "example_A.exr").exists():
        pytest.skip(f"no example frame in {path}")
    return path


@pytest.fixture(scope="session")
def sspc_cli():
    """The `sspc` command built beside the module."""
    path = pathlib.Path(os.environ.get("SSPC_CLI", REPO / "build" / "bin" / "sspc"))
    if not path.exists():
        pytest.skip(f"no sspc command at {path}")
    return path
