# SPDX-License-Identifier: GPL-3.0-or-later
"""sspc.correct() on arrays: shapes, dtypes, strided views read in place, the result's layout."""

import numpy as np
import pytest

import sspc
from conftest import make_frame, run


def test_result_is_a_new_rgb_float32_array_with_a_report(frame):
    image, report = run(frame)
    assert image.shape == (32, 32, 3)
    assert image.dtype == np.float32
    assert image.flags.c_contiguous and image.flags.writeable and image.flags.owndata
    assert np.isfinite(image).all() and (image >= 0).all()
    assert report["features"] == ["albedo", "normal"]
    assert report["options"]["epochs"] == 1 and report["options"]["window"] == 5
    assert report["adam_steps"] == 2  # the warm-up step and one epoch of one batch
    assert len(report["loss_per_epoch"]) == 1
    assert report["converted_inputs"] == []
    assert report["total_seconds"] > 0 and report["threads"] == 1


def test_four_channel_inputs_ignore_alpha():
    rgba = make_frame(channels=4)
    assert all(rgba[k].shape[2] == 4 for k in ("noisy_a", "noisy_b", "denoised_a", "denoised_b"))
    rgba["denoised_a"][..., 3] = 0.0
    rgba["denoised_b"][..., 3] = 7.0
    rgb = {k: np.ascontiguousarray(v[..., :3]) for k, v in rgba.items()}
    a, report = run(rgba)
    b, _ = run(rgb)
    assert a.shape == (32, 32, 3)
    assert report["converted_inputs"] == []
    assert np.array_equal(a, b)


@pytest.mark.parametrize("dtype", [np.float16, np.float64])
def test_float16_and_float64_are_converted(frame, dtype):
    reference, _ = run(frame)
    converted = {k: v.astype(dtype) for k, v in frame.items()}
    image, report = run(converted)
    assert image.dtype == np.float32
    assert sorted(report["converted_inputs"]) == sorted(frame)
    if dtype == np.float64:  # float32 -> float64 -> float32 is exact
        assert np.array_equal(image, reference)
    else:
        assert np.allclose(image, reference, atol=0.05)


def test_byte_swapped_float32_is_converted_and_gives_the_same_result(frame):
    reference, _ = run(frame)
    swapped = dict(frame, noisy_a=frame["noisy_a"].astype(frame["noisy_a"].dtype.newbyteorder()))
    image, report = run(swapped)
    assert report["converted_inputs"] == ["noisy_a"]
    assert np.array_equal(image, reference)


def strided_views(frame):
    """The frame's arrays as views of other layouts: slices of bigger arrays, a transposed
    array, reversed channel order, planar storage, an RGBA array's RGB."""
    views = {}
    for i, (key, array) in enumerate(frame.items()):
        h, w, c = array.shape
        kind = i % 5
        if kind == 0:  # every other pixel and row of a twice larger array
            big = np.zeros((2 * h, 2 * w, c), np.float32)
            big[::2, ::2] = array
            views[key] = big[::2, ::2]
        elif kind == 1:  # a transposed (column-major) image
            views[key] = np.ascontiguousarray(array.transpose(1, 0, 2)).transpose(1, 0, 2)
        elif kind == 2:  # channels stored in reverse, read through a negative stride
            views[key] = np.ascontiguousarray(array[..., ::-1])[..., ::-1]
        elif kind == 3:  # planar storage (C x H x W) viewed as H x W x C
            views[key] = np.ascontiguousarray(array.transpose(2, 0, 1)).transpose(1, 2, 0)
        else:  # RGB of an RGBA array, upside down
            rgba = np.ones((h, w, 4), np.float32)
            rgba[..., :3] = array[::-1]
            views[key] = rgba[::-1, :, :3]
    return views


def test_strided_views_are_read_in_place_and_give_the_same_result(frame):
    reference, _ = run(frame)
    views = strided_views(frame)
    assert not any(v.flags.c_contiguous for v in views.values())
    image, report = run(views)
    assert report["converted_inputs"] == []  # no copy: the core reads the strides
    assert np.array_equal(image, reference)


def test_misaligned_float32_is_copied_not_misread(frame):
    reference, _ = run(frame)
    raw = np.zeros(frame["noisy_b"].nbytes + 1, np.uint8)
    misaligned = raw[1:].view(np.float32).reshape(frame["noisy_b"].shape)
    misaligned[...] = frame["noisy_b"]
    image, report = run(dict(frame, noisy_b=misaligned))
    assert report["converted_inputs"] == ["noisy_b"]
    assert np.array_equal(image, reference)


def test_read_only_arrays_and_lists_are_accepted(frame):
    reference, _ = run(frame)
    for array in frame.values():
        array.flags.writeable = False
    image, _ = run(frame)
    assert np.array_equal(image, reference)
    image, report = run(dict(frame, noisy_a=frame["noisy_a"].tolist()))
    assert report["converted_inputs"] == ["noisy_a"]
    assert np.array_equal(image, reference)


def test_inputs_are_not_modified(frame):
    copies = {k: v.copy() for k, v in frame.items()}
    run(frame)
    for key, array in frame.items():
        assert np.array_equal(array, copies[key]), key


def test_features_are_optional_and_shrink_the_model(frame):
    plain = {k: frame[k] for k in ("noisy_a", "noisy_b", "denoised_a", "denoised_b")}
    _, without = run(plain)
    _, with_features = run(frame)
    assert without["features"] == []
    assert without["network_inputs"] < with_features["network_inputs"]


def test_visibility_and_depth_accept_two_and_three_dimensional_arrays(frame):
    visibility = np.linspace(0, 1, 32 * 32, dtype=np.float32).reshape(32, 32)
    depth = np.full((32, 32, 1), 3.0, np.float32)
    a, report = run(frame, visibility_a=visibility, visibility_b=visibility[..., None],
                    depth_a=depth, depth_b=depth[..., 0], use_depth=True)
    assert report["features"] == ["albedo", "normal", "visibility", "depth"]
    b, _ = run(frame, visibility_a=visibility[..., None], visibility_b=visibility,
               depth_a=depth[..., 0], depth_b=depth, use_depth=True)
    assert np.array_equal(a, b)


def test_depth_is_used_only_with_use_depth(frame):
    depth = np.full((32, 32), 3.0, np.float32)
    _, default = run(frame, depth_a=depth, depth_b=depth)
    assert "depth" not in default["features"]
    _, used = run(frame, depth_a=depth, depth_b=depth, use_depth=True)
    assert used["features"][-1] == "depth"


def test_rectangular_frames_keep_height_and_width(frame):
    f = make_frame(height=24, width=40)
    image, _ = run(f, patch_size=16, patch_stride=16)
    assert image.shape == (24, 40, 3)


def test_options_object_and_keyword_overrides(frame):
    base = sspc.Options("fast", epochs=1, window=5, patch_size=32, patch_stride=32,
                        hidden_layers=2, batch_size=4, threads=1)
    args = [frame[k] for k in ("noisy_a", "noisy_b", "denoised_a", "denoised_b")]
    features = {k: v for k, v in frame.items() if k.startswith(("albedo", "normal"))}
    a, report = sspc.correct(*args, **features, options=base)
    b, _ = run(frame, preset="fast")
    assert report["options"]["preset"] == "fast"
    assert np.array_equal(a, b)
    c, report = sspc.correct(*args, **features, options=base, seed=5)
    assert report["options"]["seed"] == 5
    assert not np.array_equal(a, c)


def test_same_inputs_and_options_give_bit_identical_results(frame):
    a, _ = run(frame, seed=3)
    b, _ = run(frame, seed=3)
    assert np.array_equal(a.view(np.uint32), b.view(np.uint32))
