# SPDX-License-Identifier: GPL-3.0-or-later
"""No reference or memory leaks across 100 calls on a tiny image, on success and on errors."""

import gc
import sys
import tracemalloc

import numpy as np
import pytest

import sspc
from conftest import make_frame

#: The smallest useful run: a 16 x 16 frame, one 8 x 8 patch size, a one-layer network.
MINIMAL = dict(epochs=1, window=3, patch_size=8, patch_stride=8, hidden_layers=1, hidden_width=8,
               batch_size=4, threads=1)
CALLS = 100


def refcounts(objects):
    return [sys.getrefcount(o) for o in objects]


def repeat(call, calls=CALLS):
    """Runs `call` 10 times to warm up, then `calls` times under tracemalloc; returns the
    growth of traced memory in bytes."""
    for _ in range(10):
        call()
    gc.collect()
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        for _ in range(calls):
            call()
        gc.collect()
        after = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    return after - before


def test_correct_keeps_no_references_and_no_memory():
    frame = make_frame(16, 16)
    arrays = list(frame.values())
    options = sspc.Options(**MINIMAL)

    def progress(fraction, stage):
        return None

    watched = arrays + [options, progress]
    before = refcounts(watched)

    def call():
        image, report = sspc.correct(frame["noisy_a"], frame["noisy_b"], frame["denoised_a"],
                                     frame["denoised_b"], albedo_a=frame["albedo_a"],
                                     albedo_b=frame["albedo_b"], normal_a=frame["normal_a"],
                                     normal_b=frame["normal_b"], options=options,
                                     progress=progress)
        assert sys.getrefcount(image) == 2  # this name and getrefcount's argument only
        assert image.shape == (16, 16, 3)

    growth = repeat(call)
    assert refcounts(watched) == before
    assert growth < 64 * 1024, f"{growth} bytes more after {CALLS} calls"


def test_converted_inputs_are_freed():
    frame = {k: v.astype(np.float64) for k, v in make_frame(16, 16, features=False).items()}
    before = refcounts(frame.values())
    growth = repeat(lambda: sspc.correct(*frame.values(), **MINIMAL))
    assert refcounts(frame.values()) == before
    assert growth < 64 * 1024, f"{growth} bytes more after {CALLS} calls"


def test_errors_keep_no_references():
    frame = make_frame(16, 16, features=False)
    bad = frame["noisy_b"][:8]
    watched = list(frame.values()) + [bad]
    before = refcounts(watched)

    def call():
        with pytest.raises(ValueError):
            sspc.correct(frame["noisy_a"], bad, frame["denoised_a"], frame["denoised_b"],
                         **MINIMAL)
        with pytest.raises(sspc.Cancelled):
            sspc.correct(*frame.values(), progress=lambda f, s: False, **MINIMAL)
        with pytest.raises(ZeroDivisionError):
            sspc.correct(*frame.values(), progress=lambda f, s: 1 / 0, **MINIMAL)

    growth = repeat(call)
    assert refcounts(watched) == before
    assert growth < 64 * 1024, f"{growth} bytes more after {CALLS} calls"
