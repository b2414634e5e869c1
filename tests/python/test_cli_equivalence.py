# SPDX-License-Identifier: GPL-3.0-or-later
"""The same result as the `sspc` command on the example frame, bit for bit: correct_files()
runs the command's file route, and correct() on the passes read with OpenImageIO gives the
command's SSPC pass."""

import os
import subprocess

import numpy as np
import pytest

import sspc

oiio = pytest.importorskip("OpenImageIO")

#: The command's options of this test, and the same for correct_files() / correct().
CLI_OPTIONS = ["--preset", "fast", "--seed", "0", "--threads", "2"]
OPTIONS = dict(preset="fast", seed=0, threads=2)


def read_exr(path):
    """(spec, H x W x C float32 pixels) of subimage 0 of `path`."""
    image = oiio.ImageInput.open(str(path))
    assert image, oiio.geterror()
    spec = image.spec()
    pixels = image.read_image(0, 0, 0, spec.nchannels, "float")
    image.close()
    return spec, pixels


def channels(spec, pixels, pass_name, suffixes):
    """The channels `pass_name`.<suffix> of an image, as an H x W x len(suffixes) view."""
    names = list(spec.channelnames)
    return pixels[..., [names.index(f"{pass_name}.{s}") for s in suffixes]]


def attributes(spec):
    return {a.name: a.value for a in spec.extra_attribs}


@pytest.fixture(scope="module")
def cli_output(tmp_path_factory, sspc_cli, example_data):
    """The command's output on the example frame (run once for this file)."""
    out = tmp_path_factory.mktemp("cli") / "cli.exr"
    subprocess.run(
        [str(sspc_cli), str(example_data / "example_A.exr"), str(example_data / "example_B.exr"),
         "-o", str(out), "-q", *CLI_OPTIONS],
        check=True, timeout=240)
    return read_exr(out)


@pytest.fixture(scope="module")
def files_run(tmp_path_factory, example_data):
    """correct_files() on the example frame with the same options: (report, spec, pixels, dir)."""
    folder = tmp_path_factory.mktemp("py")
    out = folder / "py.exr"
    report = sspc.correct_files(example_data / "example_A.exr",
                                str(example_data / "example_B.exr"), out, **OPTIONS)
    return (report, *read_exr(out), folder)


def test_correct_files_writes_the_same_file_as_the_command(cli_output, files_run):
    cli_spec, cli_pixels = cli_output
    _, spec, pixels, _ = files_run
    assert list(spec.channelnames) == list(cli_spec.channelnames)
    assert "ViewLayer.SSPC.R" in spec.channelnames
    sspc_pass = lambda s, p: channels(s, p, "ViewLayer.SSPC", "RGB")
    assert np.array_equal(sspc_pass(spec, pixels).view(np.uint32),
                          sspc_pass(cli_spec, cli_pixels).view(np.uint32))
    assert np.array_equal(pixels.view(np.uint32), cli_pixels.view(np.uint32))  # every channel
    sspc_attributes = {k: v for k, v in attributes(spec).items() if k.startswith("sspc:")}
    cli_attributes = {k: v for k, v in attributes(cli_spec).items() if k.startswith("sspc:")}
    assert sspc_attributes == cli_attributes and sspc_attributes["sspc:preset"] == "fast"


def test_correct_files_returns_the_run_report(files_run, example_data):
    report, _, _, folder = files_run
    assert report["sspc_version"] == sspc.__version__
    assert report["output"].endswith("py.exr")
    [layer] = report["view_layers"]
    assert layer["view_layer"] == "ViewLayer"
    assert layer["options"]["preset"] == "fast" and layer["options"]["threads"] == 2
    assert layer["features"] == ["albedo", "normal"]
    assert layer["inputs"]["noisy_a"].endswith("example_A.exr: ViewLayer.Combined")
    assert layer["inputs"]["denoised_b"].endswith("example_B.exr: Composite.Combined")
    assert isinstance(report["notes"], list)
    assert sorted(os.listdir(folder)) == ["py.exr"]  # the temporary file was renamed


def test_correct_on_the_passes_gives_the_command_sspc_pass(cli_output, example_data):
    spec_a, a = read_exr(example_data / "example_A.exr")
    spec_b, b = read_exr(example_data / "example_B.exr")
    inputs = {}
    for half, spec, pixels in (("a", spec_a, a), ("b", spec_b, b)):
        inputs[f"noisy_{half}"] = channels(spec, pixels, "ViewLayer.Combined", "RGB")
        inputs[f"denoised_{half}"] = channels(spec, pixels, "Composite.Combined", "RGB")
        inputs[f"albedo_{half}"] = channels(spec, pixels, "ViewLayer.Denoising Albedo", "RGB")
        inputs[f"normal_{half}"] = channels(spec, pixels, "ViewLayer.Denoising Normal", "XYZ")
    image, report = sspc.correct(inputs.pop("noisy_a"), inputs.pop("noisy_b"),
                                 inputs.pop("denoised_a"), inputs.pop("denoised_b"),
                                 **inputs, **OPTIONS)
    assert report["converted_inputs"] == []
    cli_spec, cli_pixels = cli_output
    expected = channels(cli_spec, cli_pixels, "ViewLayer.SSPC", "RGB")
    assert image.shape == expected.shape == (128, 128, 3)
    assert np.array_equal(image.view(np.uint32), expected.view(np.uint32))


def test_correct_files_cancelled_writes_nothing(tmp_path, example_data):
    out = tmp_path / "never.exr"
    with pytest.raises(sspc.Cancelled):
        sspc.correct_files(example_data / "example_A.exr", example_data / "example_B.exr", out,
                           preset="fast", threads=2, progress=lambda fraction, stage: False)
    assert os.listdir(tmp_path) == []  # neither the output nor its temporary file


def test_correct_files_accepts_an_options_object(tmp_path, example_data):
    options = sspc.Options("fast", epochs=1, window=5, hidden_layers=2, threads=2)
    report = sspc.correct_files(example_data / "example_A.exr", example_data / "example_B.exr",
                                tmp_path / "o.exr", options=options, report=tmp_path / "r.json")
    layer = report["view_layers"][0]
    assert layer["options"]["epochs"] == 1 and layer["options"]["hidden_layers"] == 2
    assert (tmp_path / "r.json").exists() and (tmp_path / "o.exr").exists()
