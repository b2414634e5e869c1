# SPDX-License-Identifier: GPL-3.0-or-later
"""sspc.correct_files(denoiser=f): the file route with a denoiser the caller brings, for seeds
no denoiser has seen (sspc.oidn passes OpenImageDenoise here; these tests a plain function)."""

import os

import numpy as np
import pytest

import sspc
from conftest import TINY

EXAMPLE = os.environ.get("SSPC_EXAMPLE_DATA", os.path.join(os.path.dirname(__file__), "..",
                                                           "..", "examples", "data"))
SEED_A, SEED_B = (os.path.join(EXAMPLE, "example_%s.exr" % h) for h in "AB")


def box_blur(noisy, albedo, normal):
    """A 3x3 box blur of the noisy image."""
    padded = np.pad(noisy, ((1, 1), (1, 1), (0, 0)), mode="edge")
    h, w = noisy.shape[:2]
    return sum(padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3)) / 9.0


def test_the_denoiser_gets_each_halfs_passes_and_its_image_is_corrected(tmp_path):
    calls = []

    def denoiser(noisy, albedo, normal):
        calls.append((noisy.copy(), albedo is not None, normal is not None))
        return box_blur(noisy, albedo, normal)

    out = tmp_path / "out.exr"
    report = sspc.correct_files(SEED_A, SEED_B, out, preset="paper", denoiser=denoiser, **TINY)
    assert out.is_file()
    assert len(calls) == 2, "once per half"
    (noisy_a, has_albedo, has_normal), (noisy_b, _, _) = calls
    assert noisy_a.shape == (128, 128, 3) and noisy_a.dtype == np.float32
    assert has_albedo and has_normal
    assert not np.array_equal(noisy_a, noisy_b), "the two halves, not one twice"
    layer = report["view_layers"][0]
    assert "test_external_denoiser.test_the_denoiser_gets_each_halfs_passes_and_its_image_is_" \
           "corrected.<locals>.denoiser of " in layer["inputs"]["denoised_a"], layer["inputs"]
    # The same correction as with the blurred images given as separate files: the denoiser
    # is only where the images come from.
    import OpenImageIO as oiio
    files = []
    for h, noisy in (("a", noisy_a), ("b", noisy_b)):
        path = str(tmp_path / ("blur_%s.exr" % h))
        buf = oiio.ImageBuf(oiio.ImageSpec(128, 128, 3, oiio.FLOAT))
        buf.set_pixels(oiio.ROI(), box_blur(noisy, None, None).astype(np.float32))
        assert buf.write(path), buf.geterror()
        files.append(path)
    again = tmp_path / "again.exr"
    sspc.correct_files(SEED_A, SEED_B, again, preset="paper", denoised_a=files[0],
                       denoised_b=files[1], **TINY)
    read = lambda p: oiio.ImageBuf(str(p)).get_pixels(oiio.FLOAT)  # noqa: E731
    names = list(oiio.ImageBuf(str(out)).spec().channelnames)
    sspc_channels = [i for i, n in enumerate(names) if n.startswith("ViewLayer.SSPC.")]
    assert len(sspc_channels) >= 3
    assert np.array_equal(read(out)[..., sspc_channels], read(again)[..., sspc_channels])


def test_what_the_denoiser_raises_ends_the_run_and_nothing_is_written(tmp_path):
    class Broken(Exception):
        pass

    def denoiser(noisy, albedo, normal):
        raise Broken("no licence")

    out = tmp_path / "out.exr"
    with pytest.raises(Broken, match="no licence"):
        sspc.correct_files(SEED_A, SEED_B, out, preset="fast", denoiser=denoiser, **TINY)
    assert os.listdir(tmp_path) == []


def test_a_wrong_shape_is_an_error_naming_the_denoiser_and_the_half(tmp_path):
    def denoiser(noisy, albedo, normal):
        return noisy[:10]

    with pytest.raises(OSError, match=r"denoiser failed on 'ViewLayer', seed A: it returned an "
                                      r"array of shape \(10, 128, 3\), not \(128, 128, 3\)"):
        sspc.correct_files(SEED_A, SEED_B, tmp_path / "out.exr", preset="fast",
                           denoiser=denoiser, **TINY)
    assert os.listdir(tmp_path) == []


def test_a_denoiser_and_a_denoised_file_contradict_each_other(tmp_path):
    with pytest.raises(OSError, match="denoised_a is given but so is a denoiser"):
        sspc.correct_files(SEED_A, SEED_B, tmp_path / "out.exr", preset="fast",
                           denoiser=box_blur, denoised_a=SEED_A, denoised_b=SEED_B, **TINY)
    with pytest.raises(OSError, match="denoised_pass is given but so is a denoiser"):
        sspc.correct_files(SEED_A, SEED_B, tmp_path / "out.exr", preset="fast",
                           denoiser=box_blur, denoised_pass="Composite.Combined", **TINY)
    with pytest.raises(TypeError, match="denoiser must be a callable"):
        sspc.correct_files(SEED_A, SEED_B, tmp_path / "out.exr", denoiser="oidn")
