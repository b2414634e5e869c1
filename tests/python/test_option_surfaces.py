# SPDX-License-Identifier: GPL-3.0-or-later
"""Every option of the table round-trips through every surface: sspc.Options, correct(),
correct_files() and the `sspc` command (its --report and the output's sspc:* metadata) all
take it by its one name (the command with dashes) and report the value given."""

import json
import subprocess

import pytest

import sspc
from conftest import TINY, run

oiio = pytest.importorskip("OpenImageIO")

# Values that keep each run short; every other option gets one derived from its type.
CHEAP_VALUES = {"epochs": 2, "window": 3, "patch_size": 16, "patch_stride": 16, "batch_size": 3,
                "hidden_layers": 1, "hidden_width": 4, "threads": 1, "safety_tile": 8,
                "early_stopping_patience": 1, "time_budget": 1.5, "seed": 2**64 - 1}
# What an option needs beside it to be valid (validate()'s rules).
NEEDS = {"early_stopping_patience": {"held_out": True}, "auto_select": {"held_out": True},
         "refit": {"auto_select": True, "held_out": True}}
OPTIONS = [o["name"] for o in sspc.option_table()]


def value_for(option):
    """A valid value of `option` other than the paper's."""
    name, kind = option["name"], option["type"]
    default = getattr(sspc.preset("paper"), name)
    if name in CHEAP_VALUES:
        value = CHEAP_VALUES[name]
    elif kind == "bool":
        value = not default
    elif kind == "setting":
        value = "B"
    elif kind == "float":
        value = default / 2 + 0.25
    else:
        value = int(option["min"]) + 1
    assert value != default, name
    return value


def cases():
    for option in sspc.option_table():
        yield option["name"], value_for(option)


def command_flags(overrides):
    flags = []
    for name, value in overrides.items():
        flag = "--" + name.replace("_", "-")
        if isinstance(value, bool):
            flags.append(flag if value else "--no-" + flag[2:])
        else:
            flags += [flag, str(value)]
    return flags


def overrides_of(name, value):
    return {**TINY, **NEEDS.get(name, {}), name: value}


def test_every_option_is_covered():
    assert [name for name, _ in cases()] == OPTIONS
    assert set(CHEAP_VALUES) | set(NEEDS) <= set(OPTIONS)


@pytest.mark.parametrize("name,value", list(cases()))
def test_options_class(name, value):
    options = sspc.Options("paper", **NEEDS.get(name, {}), **{name: value})
    assert getattr(options, name) == value
    assert options.to_dict()[name] == value
    assert sspc.Options(**options.to_dict()) == options


@pytest.mark.parametrize("name,value", list(cases()))
def test_correct(frame, name, value):
    _, report = run(frame, **NEEDS.get(name, {}), **{name: value})
    if not (report["options"]["auto_select"] and name in ("window", "hidden_layers")):
        assert report["options"][name] == value


@pytest.mark.parametrize("name,value", list(cases()))
def test_command_and_correct_files(tmp_path, sspc_cli, example_data, name, value):
    seeds = [str(example_data / "example_A.exr"), str(example_data / "example_B.exr")]
    overrides = overrides_of(name, value)
    subprocess.run([str(sspc_cli), *seeds, "-o", str(tmp_path / "cli.exr"), "-q",
                    "--report", str(tmp_path / "cli.json"), *command_flags(overrides)],
                   check=True, timeout=240)
    cli = json.loads((tmp_path / "cli.json").read_text())["view_layers"][0]["options"]
    files = sspc.correct_files(*seeds, tmp_path / "py.exr", **overrides)
    python = files["view_layers"][0]["options"]
    assert cli == python
    if not (python["auto_select"] and name in ("window", "hidden_layers")):
        assert python[name] == value
    image = oiio.ImageInput.open(str(tmp_path / "cli.exr"))
    metadata = image.spec().getattribute("sspc:" + name)
    image.close()
    # EXR attributes: booleans as 0/1, the 64-bit seed and the setting as text.
    if isinstance(value, float):
        assert metadata == pytest.approx(value)
    elif isinstance(value, bool):
        assert metadata == int(value)
    else:
        assert metadata == (str(value) if name in ("seed", "setting") else value)
