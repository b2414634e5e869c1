# SPDX-License-Identifier: GPL-3.0-or-later
"""Bad inputs raise the right exception with a message that names the argument at fault."""

import numpy as np
import pytest

import sspc
from conftest import TINY, run


def expect(exception, match, frame, **options):
    with pytest.raises(exception, match=match) as info:
        run(frame, **options)
    return str(info.value)


def test_mismatched_sizes_name_both_buffers(frame):
    message = expect(ValueError, "noisy_b", dict(frame, noisy_b=frame["noisy_b"][:16]))
    assert message == "noisy_b is 32x16 but noisy_a is 32x32"
    expect(ValueError, "normal_a is 32x31 but noisy_a is 32x32",
           dict(frame, normal_a=frame["normal_a"][:31]))


@pytest.mark.parametrize("dtype", [np.int32, np.uint8, bool, np.complex64, object])
def test_other_dtypes_are_value_errors(frame, dtype):
    message = expect(ValueError, "denoised_a has dtype",
                     dict(frame, denoised_a=frame["denoised_a"].astype(dtype)))
    assert "float32" in message


@pytest.mark.parametrize("shape", [(32, 32), (32, 32, 2), (32, 32, 5), (32,), (1, 32, 32, 3)])
def test_colour_shapes_other_than_hxwx3_or_4_are_value_errors(frame, shape):
    bad = np.zeros(shape, np.float32)
    message = expect(ValueError, "noisy_a must be an H x W x 3 or H x W x 4 array",
                     dict(frame, noisy_a=bad))
    assert str(shape).replace(" ", "") in message.replace(" ", "")


def test_empty_images_are_value_errors(frame):
    expect(ValueError, r"noisy_a is empty \(shape \(0, 32, 3\)\)",
           dict(frame, noisy_a=np.zeros((0, 32, 3), np.float32)))


def test_visibility_of_the_wrong_rank_is_a_value_error(frame):
    expect(ValueError, "visibility_a must be an H x W or H x W x C array", frame,
           visibility_a=np.zeros((32,), np.float32), visibility_b=np.zeros((32,), np.float32))


def test_one_half_of_a_feature_is_a_value_error(frame):
    f = dict(frame)
    del f["albedo_b"]
    expect(ValueError, "albedo_a is given but albedo_b is not: give both halves or neither", f)


def test_missing_and_non_array_inputs_are_type_errors(frame):
    expect(TypeError, r"noisy_a is required \(got None\)", dict(frame, noisy_a=None))
    expect(TypeError, "noisy_b must be a NumPy array", dict(frame, noisy_b=[[1.0], [1.0, 2.0]]))


def test_bad_option_values_are_value_errors_with_the_core_message(frame):
    expect(ValueError, r"bad option: window must be odd \(got 4\)", frame, window=4)
    expect(ValueError, r"bad option: patch_size must be in \[8, 1024\] \(got 4\)", frame,
           patch_size=4)
    expect(ValueError, "bad option: threads must be >= 0", frame, threads=-1)
    expect(ValueError, r"setting must be A, B, C or D \(got 'E'\)", frame, setting="E")
    expect(ValueError, r"unknown preset 'slow' \(have: fast, balanced, paper, auto\)", frame,
           preset="slow")
    expect(ValueError, "seed must be in", frame, seed=-1)


def test_unknown_options_and_wrong_types_are_type_errors(frame):
    message = expect(TypeError, "unknown option 'epoch'", frame, epoch=3)
    assert "epochs" in message  # the list of valid names
    expect(TypeError, r"epochs must be an int \(got str\)", frame, epochs="3")
    expect(TypeError, r"epochs must be an int \(got float\)", frame, epochs=3.0)
    expect(TypeError, r"deterministic must be True or False \(got int\)", frame, deterministic=1)
    expect(TypeError, "progress must be a callable", frame, progress="no")
    expect(TypeError, r"options must be an sspc.Options \(got dict\)", frame, options={})


def test_correct_files_errors(tmp_path, example_data):
    a, b = example_data / "example_A.exr", example_data / "example_B.exr"
    out = tmp_path / "out.exr"
    with pytest.raises(OSError, match="missing_A.exr: cannot read"):
        sspc.correct_files(tmp_path / "missing_A.exr", b, out, **TINY)
    with pytest.raises(OSError, match="cannot create a file in"):
        sspc.correct_files(a, b, tmp_path / "no" / "such" / "dir.exr", **TINY)
    with pytest.raises(OSError, match="no pass 'ViewLayer.Glossy'"):
        sspc.correct_files(a, b, out, visibility_pass="Glossy", **TINY)
    with pytest.raises(ValueError, match=r"the output is an OpenEXR file; name it \*.exr"):
        sspc.correct_files(a, b, tmp_path / "out.png", **TINY)
    with pytest.raises(ValueError, match="is also an input; refusing to overwrite it"):
        sspc.correct_files(a, b, a, **TINY)
    with pytest.raises(ValueError, match="give both seed files"):
        sspc.correct_files(a, None, out, **TINY)
    with pytest.raises(ValueError, match="bad option: window must be odd"):
        sspc.correct_files(a, b, out, window=2)
    with pytest.raises(TypeError, match="unknown option 'use_dept'"):
        sspc.correct_files(a, b, out, use_dept=True)
    with pytest.raises(TypeError, match=r"use_depth must be True or False \(got str\)"):
        sspc.correct_files(a, b, out, use_depth="yes")
    with pytest.raises(TypeError, match=r"output must be a str or os.PathLike \(got int\)"):
        sspc.correct_files(a, b, 7)
    assert list(tmp_path.iterdir()) == []  # nothing written by any of them


def test_metrics_errors(frame):
    x = frame["noisy_a"]
    with pytest.raises(ValueError, match="x is 32x32 but ref is 32x16"):
        sspc.metrics.relmse(x, x[:16])
    with pytest.raises(ValueError, match="ref must be an H x W x C array with C >= 3"):
        sspc.metrics.psnr(x, x[..., :2])
    with pytest.raises(TypeError, match=r"x is required \(got None\)"):
        sspc.metrics.mse(None, x)
    with pytest.raises(ValueError, match="x is 32x32 but ref_prev is 16x32"):
        sspc.metrics.temporal_relmse(x, x, x, x[:, :16])


def test_the_same_noisy_image_twice_is_refused_unless_allowed(frame):
    frame = dict(frame, noisy_b=frame["noisy_a"])
    with pytest.raises(ValueError, match="noisy_a and noisy_b are the same image"):
        run(frame)
    _, report = run(frame, allow_dependent_halves=True)
    assert report["halves_difference"] == 0.0
