# SPDX-License-Identifier: GPL-3.0-or-later
"""sspc.Options, sspc.presets(), sspc.preset(), sspc.metrics and sspc.__version__."""

import copy
import pickle

import numpy as np
import pytest

import sspc


def test_version_is_the_library_version():
    assert sspc.__version__.count(".") == 2
    assert all(part.isdigit() for part in sspc.__version__.split("."))


def test_presets_are_listed_fastest_first_with_descriptions():
    presets = sspc.presets()
    assert list(presets) == ["fast", "balanced", "paper", "auto"]
    assert all(isinstance(d, str) and d for d in presets.values())
    assert "20 epochs" in presets["paper"]


def test_default_options_are_the_paper_preset():
    o = sspc.Options()
    assert o == sspc.preset("paper")
    assert (o.preset, o.setting, o.window, o.epochs) == ("paper", "D", 19, 20)
    assert (o.patch_size, o.patch_stride, o.batch_size) == (128, 64, 16)
    assert (o.hidden_layers, o.hidden_width, o.warmup_step) == (8, 16, True)
    assert o.learning_rate_scale == 0.01
    assert (o.seed, o.threads, o.deterministic) == (0, 0, False)


def test_preset_with_overrides_and_attribute_changes():
    o = sspc.Options("fast", epochs=2, setting="b", seed=2**64 - 1, learning_rate_scale=0.02)
    assert (o.preset, o.epochs, o.window, o.hidden_layers) == ("fast", 2, 11, 4)
    assert o.setting == "B" and o.seed == 2**64 - 1 and o.learning_rate_scale == 0.02
    o.window = 4  # accepted here, refused when used
    with pytest.raises(ValueError, match=r"bad option: window must be odd \(got 4\)"):
        o.validate()
    o.window = 7
    o.validate()
    with pytest.raises(AttributeError):
        o.preset = "paper"  # the starting preset is a record, not a knob
    with pytest.raises(TypeError, match="hidden_width must be an int"):
        o.hidden_width = "16"


def test_options_round_trip_through_dict_copy_and_pickle():
    o = sspc.Options("balanced", epochs=3, deterministic=True, threads=2)
    d = o.to_dict()
    assert d["preset"] == "balanced" and d["epochs"] == 3 and d["deterministic"] is True
    assert sspc.Options(**d) == o
    assert copy.copy(o) == o and copy.deepcopy(o) == o and o.copy() == o
    assert pickle.loads(pickle.dumps(o)) == o
    c = o.copy()
    c.epochs = 4
    assert o.epochs == 3 and c != o
    assert repr(o).startswith("Options(preset='balanced', setting='D', window=13, epochs=3")


def test_bad_options_raise():
    with pytest.raises(ValueError, match="unknown preset 'turbo'"):
        sspc.Options("turbo")
    with pytest.raises(ValueError, match="unknown preset"):
        sspc.preset("turbo")
    with pytest.raises(TypeError, match="unknown option 'epoch'"):
        sspc.Options(epoch=3)
    with pytest.raises(ValueError, match="bad option: batch_size must be >= 1"):
        sspc.Options(batch_size=0)


def test_metrics_match_their_definitions():
    rng = np.random.default_rng(1)
    ref = rng.random((8, 9, 3), dtype=np.float32)
    x = ref + rng.normal(0, 0.1, ref.shape).astype(np.float32)
    x64, ref64 = x.astype(np.float64), ref.astype(np.float64)
    mse = np.mean((x64 - ref64) ** 2)
    relmse = np.mean((x64 - ref64) ** 2 / (ref64.mean(axis=2, keepdims=True) ** 2 + 1e-2))
    smape = np.mean(np.abs(x64 - ref64) / (np.abs(x64) + np.abs(ref64) + 1e-2))
    assert sspc.metrics.mse(x, ref) == pytest.approx(mse, rel=1e-5)
    assert sspc.metrics.relmse(x, ref) == pytest.approx(relmse, rel=1e-5)
    assert sspc.metrics.psnr(x, ref) == pytest.approx(10 * np.log10(1 / mse), rel=1e-5)
    assert sspc.metrics.smape(x, ref) == pytest.approx(smape, rel=1e-5)
    rgba = np.concatenate([x, np.zeros((8, 9, 1), np.float32)], axis=-1)  # alpha ignored
    assert sspc.metrics.mse(rgba, ref) == sspc.metrics.mse(x, ref)
    assert sspc.metrics.mse(x[::-1], ref[::-1]) == pytest.approx(mse, rel=1e-5)
    assert sspc.metrics.relmse(ref, ref) == 0.0
    # Temporal relMSE: relMSE of the frame-to-frame changes of the image and the reference.
    ref_prev = rng.random((8, 9, 3), dtype=np.float32)
    x_prev = ref_prev + rng.normal(0, 0.1, ref.shape).astype(np.float32)
    change, ref_change = x64 - x_prev.astype(np.float64), ref64 - ref_prev.astype(np.float64)
    temporal = np.mean((change - ref_change) ** 2 /
                       (ref_change.mean(axis=2, keepdims=True) ** 2 + 1e-2))
    measured = sspc.metrics.temporal_relmse(x, x_prev, ref, ref_prev)
    assert measured == pytest.approx(temporal, rel=1e-5)


def test_the_package_exports_its_api():
    for name in sspc.__all__:
        assert hasattr(sspc, name), name
    assert sspc.correct.__doc__.startswith("correct(noisy_a, noisy_b, denoised_a, denoised_b")
    assert sspc.correct_files.__doc__.startswith("correct_files(seed_a, seed_b, output")


def test_the_stub_lists_every_option():
    import ast
    import pathlib

    stub = pathlib.Path(sspc.__file__).with_name("__init__.pyi")
    tree = ast.parse(stub.read_text())
    options = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Options")
    annotated = {n.target.id for n in options.body if isinstance(n, ast.AnnAssign)}
    runtime = {n for n in dir(sspc.Options) if isinstance(getattr(sspc.Options, n), property)}
    assert annotated == runtime - {"preset"}
    correct = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "correct")
    keywords = {a.arg for a in correct.args.kwonlyargs}
    assert annotated <= keywords
    assert set(sspc.Options().to_dict()) - {"preset"} == annotated
