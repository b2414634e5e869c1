# SPDX-License-Identifier: GPL-3.0-or-later
"""NaN, Inf and huge values through the Python layer: the output stays finite and the report's
"non_finite" entries name each buffer that had any, with its counts (tests/extremes has the
engine's own suite)."""

import numpy as np
import pytest

import sspc
from conftest import make_frame, run

NAN, INF = np.float32(np.nan), np.float32(np.inf)
BUFFERS = [f"{kind['name']}_{half}" for kind in sspc.buffer_kinds() for half in "ab"]


def run_every_buffer(frame, **options):
    """run() with depth on, so that every buffer of the frame is read."""
    return run(frame, use_depth=True, **options)


def full_frame():
    """make_frame() with visibility and depth as well: every buffer the engine reads."""
    frame = make_frame()
    rng = np.random.default_rng(1)
    for half in "ab":
        frame[f"visibility_{half}"] = rng.uniform(0, 1, (32, 32)).astype(np.float32)
        frame[f"depth_{half}"] = np.full((32, 32, 1), 4.0, np.float32)
    return frame


def plant(array, dtype=np.float32):
    """A copy of `array` with NaN at 3 samples, +Inf at 2 and -Inf at 1 (corners and inside)."""
    a = np.array(array, dtype=dtype)
    flat = a.reshape(-1)
    flat[[0, 100, flat.size - 1]] = np.nan
    flat[[7, flat.size // 2]] = np.inf
    flat[33] = -np.inf
    return a


def non_finite(report):
    return {e["buffer"]: (e["nan"], e["inf"]) for e in report["non_finite"]}


def expect_finite(image, report):
    assert image.dtype == np.float32 and image.shape == (32, 32, 3)
    assert np.isfinite(image).all() and (image >= 0).all()
    losses = [report["warmup_loss"]] + report["loss_per_epoch"]
    assert all(loss is not None and np.isfinite(loss) for loss in losses), losses


def test_a_clean_frame_reports_no_non_finite_input():
    image, report = run_every_buffer(full_frame())
    expect_finite(image, report)
    assert report["non_finite"] == []


@pytest.mark.parametrize("buffer", BUFFERS)
def test_nan_and_inf_in_one_buffer_are_counted_under_its_name(buffer):
    frame = full_frame()
    frame[buffer] = plant(frame[buffer])
    image, report = run_every_buffer(frame)
    expect_finite(image, report)
    assert non_finite(report) == {buffer: (3, 3)}


def test_nan_and_inf_in_every_buffer_at_once():
    frame = {name: plant(array) for name, array in full_frame().items()}
    image, report = run_every_buffer(frame)
    expect_finite(image, report)
    assert non_finite(report) == {name: (3, 3) for name in BUFFERS}


def test_non_finite_samples_are_replaced_by_zero():
    """A NaN/Inf frame gives the same bits as the frame with those samples set to 0."""
    frame = full_frame()
    frame["noisy_a"] = plant(frame["noisy_a"])
    frame["normal_b"] = plant(frame["normal_b"])
    repaired = {k: np.where(np.isfinite(v), v, 0).astype(np.float32) for k, v in frame.items()}
    image, _ = run_every_buffer(frame)
    clean, report = run_every_buffer(repaired)
    assert report["non_finite"] == []
    np.testing.assert_array_equal(image, clean)


def test_an_all_nan_frame_gives_black():
    frame = {k: np.full_like(v, np.nan) for k, v in full_frame().items()}
    image, report = run_every_buffer(frame)
    expect_finite(image, report)
    assert (image == 0).all()  # every buffer becomes 0, and g of zeros is 0
    assert non_finite(report) == {name: (frame[name].size, 0) for name in BUFFERS}


@pytest.mark.parametrize("dtype", [np.float16, np.float64])
def test_non_finite_values_of_converted_dtypes_are_counted(dtype):
    frame = full_frame()
    frame["denoised_b"] = plant(frame["denoised_b"], dtype)
    image, report = run_every_buffer(frame)
    expect_finite(image, report)
    assert non_finite(report) == {"denoised_b": (3, 3)}


@pytest.mark.filterwarnings("ignore:overflow encountered in cast:RuntimeWarning")
def test_float64_values_beyond_float32_become_inf_and_are_counted():
    """float64 inputs are converted to float32: 1e300 overflows to Inf there."""
    frame = full_frame()
    noisy = frame["noisy_b"].astype(np.float64)
    noisy[5, 6, 1] = 1e300
    noisy[9, 2, 0] = -1e300
    frame["noisy_b"] = noisy
    image, report = run_every_buffer(frame)
    expect_finite(image, report)
    assert non_finite(report) == {"noisy_b": (0, 2)}


def test_fireflies_of_1e4_train_to_a_finite_output():
    frame = full_frame()
    for name in ("noisy_a", "noisy_b"):
        frame[name][3, 4] = 1e4
        frame[name][20, 17, 1] = 1e4
    image, report = run_every_buffer(frame)
    expect_finite(image, report)
    assert report["non_finite"] == []


@pytest.mark.parametrize("value", [1e8, np.finfo(np.float32).max / 4])
def test_huge_values_in_every_buffer_give_a_finite_untrained_output(value):
    """Without training steps the learning rate plays no part: any finite input must give a
    finite output (magnitudes are clamped to 1e10 on load)."""
    frame = full_frame()
    for name in BUFFERS:
        frame[name].reshape(-1)[[11, 500]] = np.float32(value)
    image, report = run_every_buffer(frame, epochs=0, warmup_step=False)
    assert np.isfinite(image).all() and (image >= 0).all()
    assert report["non_finite"] == []
