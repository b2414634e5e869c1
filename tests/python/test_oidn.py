# SPDX-License-Identifier: GPL-3.0-or-later
"""sspc.oidn: OpenImageDenoise (pyoidn) as the denoiser, and its one command
`python -m sspc.oidn SEED_A SEED_B -o OUT` (the sspc command's file route and output rules).

Runs in the project's .venv, which has pyoidn (tests/python/CMakeLists.txt)."""

import os
import subprocess
import sys

import numpy as np

import sspc
import sspc.oidn

EXAMPLE = os.environ.get("SSPC_EXAMPLE_DATA", os.path.join(os.path.dirname(__file__), "..",
                                                           "..", "examples", "data"))
SEED_A, SEED_B, REF = (os.path.join(EXAMPLE, "example_%s.exr" % n) for n in ("A", "B", "ref"))
QUICK = ["--preset", "fast", "--epochs", "1", "--threads", "1"]


def passes(path, *names):
    import OpenImageIO as oiio
    buf = oiio.ImageBuf(path)
    channels = list(buf.spec().channelnames)
    pixels = buf.get_pixels(oiio.FLOAT)
    return [pixels[..., [channels.index("%s.%s" % (n, c)) for c in "RGB"]] for n in names]


def relmse(x, ref):
    m = ref.mean(-1, keepdims=True)
    return float(((x - ref) ** 2 / (m * m + 1e-2)).mean())


def command(*args, python=sys.executable):
    return subprocess.run([python, "-m", "sspc.oidn", *args], capture_output=True, text=True,
                          env=os.environ, timeout=240)


def test_denoise_is_oidn_with_clean_guides_and_much_better_than_the_noisy_image():
    noisy, albedo = passes(SEED_A, "ViewLayer.Combined", "ViewLayer.Denoising Albedo")
    (ref,) = passes(REF, "ViewLayer.Combined")
    out = sspc.oidn.denoise(noisy, albedo, None)
    assert out.shape == noisy.shape and out.dtype == np.float32
    assert relmse(out, ref) < 0.2 * relmse(noisy, ref)
    assert np.array_equal(out, sspc.oidn.denoise(noisy, albedo, None)), "deterministic"
    assert not np.array_equal(out, sspc.oidn.denoise(noisy)), "the albedo guides it"


def test_one_command_denoises_corrects_and_writes_by_the_commands_rules(tmp_path):
    out = str(tmp_path / "corrected.exr")
    r = command(SEED_A, SEED_B, "-o", out, "--reference", REF, *QUICK)
    assert r.returncode == 0, r.stderr
    assert os.listdir(tmp_path) == ["corrected.exr"], "nothing but the output"
    # stdout: the sspc command's table against the reference.
    rows = {line.split()[0]: float(line.split()[2]) for line in r.stdout.splitlines()
            if line.strip().startswith(("noisy", "denoised", "corrected"))}
    assert set(rows) == {"noisy", "denoised", "corrected"}, r.stdout
    assert rows["denoised"] < 0.2 * rows["noisy"], "OIDN denoised the seeds"
    assert rows["corrected"] <= rows["denoised"], "the safety net: never worse than OIDN"
    assert "of the frame" in r.stderr or "whole frame" in r.stderr, r.stderr
    (corrected,) = passes(out, "ViewLayer.SSPC")
    (ref,) = passes(REF, "ViewLayer.Combined")
    assert abs(relmse(corrected, ref) - rows["corrected"]) < 1e-4 * rows["corrected"]
    # Every pass of seed A kept as it was.
    import OpenImageIO as oiio
    a, o = oiio.ImageBuf(SEED_A), oiio.ImageBuf(out)
    names = list(o.spec().channelnames)
    pa, po = a.get_pixels(oiio.FLOAT), o.get_pixels(oiio.FLOAT)
    for i, name in enumerate(a.spec().channelnames):
        assert np.array_equal(pa[..., i], po[..., names.index(name)]), name


def test_bad_arguments_and_unreadable_seeds_are_errors_and_write_nothing(tmp_path):
    out = str(tmp_path / "corrected.exr")
    r = command(SEED_A, SEED_B, "-o", out, "--preset", "fastest")
    assert r.returncode == 2 and "fastest" in r.stderr, r.stderr
    r = command(SEED_A, str(tmp_path / "missing.exr"), "-o", out, *QUICK)
    assert r.returncode == 1 and "missing.exr: cannot read" in r.stderr, r.stderr
    r = command(SEED_A, SEED_B, "-o", out, *QUICK, "--epochs", "-1")
    assert r.returncode == 2 and "epochs" in r.stderr, r.stderr
    assert os.listdir(tmp_path) == []


def test_without_pyoidn_it_says_what_to_install(tmp_path):
    # Debian's Python has the module but not pyoidn.
    plain = os.environ.get("SSPC_PLAIN_PYTHON", "/usr/bin/python3")
    r = command(SEED_A, SEED_B, "-o", str(tmp_path / "out.exr"), *QUICK, python=plain)
    assert r.returncode == 1, (r.returncode, r.stderr)
    assert "sspc.oidn needs pyoidn" in r.stderr and "pip install pyoidn" in r.stderr, r.stderr
    assert os.listdir(tmp_path) == []
