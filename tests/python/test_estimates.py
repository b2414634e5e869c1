# SPDX-License-Identifier: GPL-3.0-or-later
"""The reference-free error estimates, the corrected halves and the auto preset from Python."""

import numpy as np
import pytest

import sspc
from conftest import make_frame, run


def test_report_has_estimates_labelled_as_estimates(frame):
    _, report = run(frame)
    e = report["estimates"]
    assert e["valid"] is True
    assert "reference-free" in e["what"] and "estimated" in e["what"]
    assert e["held_out"] is False  # in-sample without held_out
    for key in ("noisy", "denoised", "corrected", "output"):
        assert np.isfinite(e[key]), key


def test_halves_are_the_images_whose_mean_is_the_output(frame):
    image, report, (half_a, half_b) = run(frame, halves=True)
    assert half_a.shape == half_b.shape == image.shape
    np.testing.assert_allclose(image, np.maximum(0.5 * (half_a + half_b), 0), rtol=1e-6, atol=1e-7)
    assert not np.array_equal(half_a, half_b)


def test_estimate_of_the_halves_matches_a_numpy_computation():
    # The report's "output" is the estimator of error_estimate.hpp applied to the halves:
    # ((g_h - y_o)^2 - (y_h - y_o)^2 / 2) / (d^2 + 1e-2), d the 5x5 box mean (edges
    # replicated) of mean_rgb((z_A + z_B) / 2).
    f = make_frame(48, 48, seed=3)
    _, report, (ga, gb) = run(f, halves=True, held_out=True, patch_size=16, epochs=2)
    ya, yb = np.maximum(f["noisy_a"], 0), np.maximum(f["noisy_b"], 0)
    za, zb = np.maximum(f["denoised_a"], 0), np.maximum(f["denoised_b"], 0)
    m = np.pad(((za + zb) / 2).mean(axis=2), 2, mode="edge")
    h, w = m.shape[0] - 4, m.shape[1] - 4
    box = sum(m[dy:dy + h, dx:dx + w] for dy in range(5) for dx in range(5)) / 25
    d = box[:, :, None] ** 2 + 1e-2
    noise = (ya - yb) ** 2 / 2
    ours = 0.5 * ((((ga - yb) ** 2 - noise) / d).mean() + (((gb - ya) ** 2 - noise) / d).mean())
    assert report["estimates"]["held_out"] is True
    assert report["estimates"]["output"] == pytest.approx(ours, rel=1e-4)


def test_auto_preset_lists_its_candidates_and_chooses_one():
    f = make_frame(64, 64, seed=4)
    image, report = sspc.correct(
        f.pop("noisy_a"), f.pop("noisy_b"), f.pop("denoised_a"), f.pop("denoised_b"), **f,
        preset="auto", patch_size=32, epochs=2, hidden_width=8, threads=1)
    assert np.isfinite(image).all()
    verdicts = [c["verdict"] for c in report["candidates"]]
    assert verdicts.count("chosen") == 1
    chosen = report["candidates"][verdicts.index("chosen")]
    assert chosen["model"] in report["selection"]
    assert report["features"] == chosen["features"]
    assert len(chosen["estimate_per_epoch"]) == chosen["epochs_run"]
    assert chosen["estimate"] == min(chosen["estimate_per_epoch"])
    assert report["options"]["refit"] is True and report["estimates"]["held_out"] is False
    assert report["estimates"]["output"] <= report["estimates"]["denoised"] + 1e-9


def test_new_options_round_trip_and_validate():
    o = sspc.preset("auto")
    assert o.auto_select and o.held_out and o.safety_net and o.refit
    o.time_budget = 2.5
    o.use_albedo = False
    assert o.to_dict()["time_budget"] == 2.5 and o.to_dict()["use_albedo"] is False
    with pytest.raises(TypeError, match="time_budget"):
        o.time_budget = "soon"
    with pytest.raises(ValueError, match="early_stopping_patience needs held_out"):
        run(make_frame(), early_stopping_patience=2)
    with pytest.raises(ValueError, match="refit needs auto_select"):
        run(make_frame(), refit=True)
