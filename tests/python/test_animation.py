# SPDX-License-Identifier: GPL-3.0-or-later
"""Animation: warm start in sspc.correct() (sspc.ModelState), and the file route's sequence
mode (frames=, save_state=, warm_start=; the command's --frames) with resuming from a saved
state."""

import pickle
import shutil
import subprocess

import numpy as np
import pytest

import sspc
from conftest import make_frame, run

oiio = pytest.importorskip("OpenImageIO")

#: Quick options for the example frame: a few seconds per frame on 2 cores.
QUICK = dict(preset="fast", epochs=2, warm_start_epochs=1, deterministic=True, quiet=True)


def test_a_correction_returns_its_network_and_the_next_frame_starts_from_it():
    _, first = run(make_frame(seed=1))
    state = first["model_state"]
    assert isinstance(state, sspc.ModelState)
    assert state.frames == 1 and first["warm_start_frames"] == 0
    assert state.describe() == "setting D, window 5, 2x16 network, albedo+normal"
    _, second = run(make_frame(seed=2), warm_start=state, warm_start_epochs=2)
    assert second["warm_start_frames"] == 1
    assert len(second["loss_per_epoch"]) == 2
    assert second["model_state"].frames == 2
    assert second["model_state"].adam_steps == state.adam_steps + second["adam_steps"]


def test_a_state_survives_bytes_and_pickle_and_gives_the_same_bits():
    _, first = run(make_frame(seed=1), deterministic=True)
    state = first["model_state"]
    back = sspc.ModelState.from_bytes(state.to_bytes())
    assert back == state
    assert pickle.loads(pickle.dumps(state)) == state
    image, _ = run(make_frame(seed=2), warm_start=state, deterministic=True, threads=1)
    again, _ = run(make_frame(seed=2), warm_start=back, deterministic=True, threads=2)
    assert np.array_equal(image, again)


def test_bad_warm_starts_are_refused_with_the_reason():
    _, first = run(make_frame(seed=1))
    with pytest.raises(TypeError, match="warm_start must be an sspc.ModelState"):
        run(make_frame(seed=2), warm_start=b"weights")
    with pytest.raises(ValueError, match="checksum"):
        sspc.ModelState.from_bytes(first["model_state"].to_bytes()[:-3] + b"xyz")
    with pytest.raises(ValueError, match="not an sspc model state"):
        sspc.ModelState.from_bytes(b"hello")
    with pytest.raises(ValueError, match="warm_start is a network of window 5.*window 7"):
        run(make_frame(seed=2), warm_start=first["model_state"], window=7)


@pytest.fixture(scope="module")
def sequence(tmp_path_factory, example_data):
    """Three frames (the example frame's seeds under per-frame names) corrected in one
    correct_files(frames="1-3") run, each frame's networks saved: (folder, report)."""
    folder = tmp_path_factory.mktemp("sequence")
    for frame in (1, 2, 3):
        for half in "AB":
            shutil.copy(example_data / f"example_{half}.exr",
                        folder / f"shot_{frame:04d}_{half}.exr")
    report = sspc.correct_files(folder / "shot_####_A.exr", folder / "shot_####_B.exr",
                                folder / "out_####.exr", frames="1-3",
                                save_state=folder / "state_####.sspcstate", **QUICK)
    return folder, report


def pixels(path):
    image = oiio.ImageBuf(str(path))
    assert not image.has_error, image.geterror()
    return image.get_pixels(oiio.FLOAT)


def test_a_sequence_corrects_every_frame_in_order_from_the_frame_before(sequence):
    folder, report = sequence
    assert [f["frame"] for f in report["frames"]] == [1, 2, 3]
    layers = [f["report"]["view_layers"][0] for f in report["frames"]]
    assert [layer["warm_start_frames"] for layer in layers] == [0, 1, 2]
    assert [len(layer["loss_per_epoch"]) for layer in layers] == [2, 1, 1]
    for frame in (1, 2, 3):
        assert (folder / f"out_{frame:04d}.exr").is_file()
        assert (folder / f"state_{frame:04d}.sspcstate").is_file()


def test_a_resumed_frame_from_the_saved_state_gives_the_bits_of_the_whole_run(sequence, sspc_cli):
    folder, _ = sequence
    sspc.correct_files(folder / "shot_####_A.exr", folder / "shot_####_B.exr",
                       folder / "resumed_####.exr", frames="3", threads=1,
                       warm_start=folder / "state_0002.sspcstate", **QUICK)
    assert np.array_equal(pixels(folder / "resumed_0003.exr"), pixels(folder / "out_0003.exr"))
    # The command, on one frame without --frames, from the same state.
    subprocess.run([str(sspc_cli), str(folder / "shot_0003_A.exr"), str(folder / "shot_0003_B.exr"),
                    "-o", str(folder / "cli_0003.exr"), "--preset", "fast", "--epochs", "2",
                    "--warm-start-epochs", "1", "--deterministic", "-q",
                    "--warm-start", str(folder / "state_0002.sspcstate")], check=True, timeout=240)
    assert np.array_equal(pixels(folder / "cli_0003.exr"), pixels(folder / "out_0003.exr"))
    # Started from scratch instead, frame 3 is another image.
    sspc.correct_files(folder / "shot_0003_A.exr", folder / "shot_0003_B.exr",
                       folder / "cold_0003.exr", **QUICK)
    assert not np.array_equal(pixels(folder / "cold_0003.exr"), pixels(folder / "out_0003.exr"))


def test_sequence_and_state_errors_name_the_file_or_option(sequence, tmp_path):
    folder, _ = sequence
    seeds = (folder / "shot_####_A.exr", folder / "shot_####_B.exr")
    with pytest.raises(ValueError, match="output .*out.exr needs a run of '#'"):
        sspc.correct_files(*seeds, tmp_path / "out.exr", frames="1-3", **QUICK)
    with pytest.raises(ValueError, match="--frames must be FIRST-LAST"):
        sspc.correct_files(*seeds, tmp_path / "o_#.exr", frames="3-1", **QUICK)
    damaged = tmp_path / "damaged.sspcstate"
    damaged.write_bytes((folder / "state_0001.sspcstate").read_bytes()[:-7])
    with pytest.raises(OSError, match="damaged.sspcstate: .*(truncated|checksum)"):
        sspc.correct_files(*seeds, tmp_path / "o_#.exr", frames="2", warm_start=damaged, **QUICK)
    with pytest.raises(OSError, match="frame 2: ViewLayer: warm_start is a network of window 11"):
        sspc.correct_files(*seeds, tmp_path / "o_#.exr", frames="2",
                           warm_start=folder / "state_0001.sspcstate",
                           **{**QUICK, "preset": "balanced"})
    assert not list(tmp_path.glob("o_*"))  # nothing written by a failed frame


def layer_pixels(path, layer):
    image = oiio.ImageBuf(str(path))
    names = list(image.spec().channelnames)
    return image.get_pixels(oiio.FLOAT)[..., [names.index(layer + "." + c) for c in "RGB"]]


def test_a_sequence_with_references_reports_the_temporal_metric(sequence, example_data):
    folder, _ = sequence
    for frame in (1, 2):
        shutil.copy(example_data / "example_ref.exr", folder / f"ref_{frame:04d}.exr")
    report = sspc.correct_files(folder / "shot_####_A.exr", folder / "shot_####_B.exr",
                                folder / "measured_####.exr", frames="1-2",
                                reference=folder / "ref_####.exr",
                                **{**QUICK, "preset": "paper", "window": 5, "hidden_layers": 2})
    assert "temporal" not in report["frames"][0]
    (temporal,) = report["frames"][1]["temporal"]
    assert temporal["view_layer"] == "ViewLayer" and temporal["from_frame"] == 1
    # The frames are one frame twice: the inputs do not change, the warm-started output does
    # (no safety net, which could give both frames back to the same denoised image).
    assert temporal["noisy"] == 0.0 and temporal["denoised"] == 0.0
    ref = layer_pixels(folder / "ref_0001.exr", "ViewLayer.Combined")
    expected = sspc.metrics.temporal_relmse(
        layer_pixels(folder / "measured_0002.exr", "ViewLayer.SSPC"),
        layer_pixels(folder / "measured_0001.exr", "ViewLayer.SSPC"), ref, ref)
    assert expected > 0.0
    assert temporal["corrected"] == pytest.approx(expected, rel=1e-6)
    assert "temporal relMSE from frame 1 to 2" in report["metrics_table"]


def with_depth(frame, depth=1.0):
    height, width = frame["noisy_a"].shape[:2]
    plane = np.full((height, width), depth, np.float32)
    return {**frame, "depth_a": plane, "depth_b": plane.copy()}


def test_the_motion_pass_lets_a_warm_started_frame_blend_towards_the_frame_before():
    still = np.zeros((32, 32, 2), np.float32)  # a static scene: nothing moved
    _, first = run(with_depth(make_frame(seed=1)), deterministic=True)
    assert first["temporal_history"] == {"used": False, "share": 0.0}
    state = first["model_state"]
    image, second = run(with_depth(make_frame(seed=2)), warm_start=state, motion=still,
                        deterministic=True)
    assert second["temporal_history"]["used"] and second["temporal_history"]["share"] > 0.0
    plain, third = run(with_depth(make_frame(seed=2)), warm_start=state, deterministic=True)
    assert not third["temporal_history"]["used"]  # no motion pass: this frame alone
    off, _ = run(with_depth(make_frame(seed=2)), warm_start=state, motion=still,
                 deterministic=True, temporal_history=False)
    assert np.array_equal(plain, off) and not np.array_equal(image, off)
    with pytest.raises(ValueError, match=r"motion must be an H x W x C array with C >= 2"):
        run(with_depth(make_frame(seed=2)), warm_start=state, motion=still[..., 0])
    with pytest.raises(ValueError, match="motion is 16x32 but noisy_a is 32x32"):
        run(with_depth(make_frame(seed=2)), warm_start=state, motion=still[:, :16])


def add_vector_pass(source, target):
    """`source` with a zero Vector pass (a static shot) as Blender writes one."""
    image = oiio.ImageBuf(str(source))
    spec = image.spec()
    pixels = image.get_pixels(oiio.FLOAT)
    names = list(spec.channelnames) + ["ViewLayer.Vector." + c for c in "XYZW"]
    out_spec = oiio.ImageSpec(spec.width, spec.height, len(names), oiio.FLOAT)
    out_spec.channelnames = names
    out = oiio.ImageBuf(out_spec)
    out.set_pixels(oiio.ROI(), np.concatenate(
        [pixels, np.zeros(pixels.shape[:2] + (4,), np.float32)], axis=-1))
    assert out.write(str(target)), out.geterror()


def test_a_shot_with_a_vector_pass_uses_the_history_and_resumes_with_the_same_bits(
        example_data, tmp_path, sspc_cli):
    for frame in (1, 2, 3):
        for half in "AB":
            add_vector_pass(example_data / f"example_{half}.exr",
                            tmp_path / f"shot_{frame:04d}_{half}.exr")
    seeds = (tmp_path / "shot_####_A.exr", tmp_path / "shot_####_B.exr")
    report = sspc.correct_files(*seeds, tmp_path / "out_####.exr", frames="1-3",
                                save_state=tmp_path / "state_####.sspcstate", **QUICK)
    history = [f["report"]["view_layers"][0]["temporal_history"] for f in report["frames"]]
    assert not history[0]["used"] and history[1]["used"] and history[2]["used"]
    assert history[1]["share"] > 0.0
    # The state holds the output now: resuming frame 3 gives the whole run's bits.
    sspc.correct_files(*seeds, tmp_path / "resumed_####.exr", frames="3", threads=1,
                       warm_start=tmp_path / "state_0002.sspcstate", **QUICK)
    assert np.array_equal(pixels(tmp_path / "resumed_0003.exr"), pixels(tmp_path / "out_0003.exr"))
    # The command says what it took; without the history the frame is another image.
    done = subprocess.run([str(sspc_cli), str(tmp_path / "shot_0003_A.exr"),
                           str(tmp_path / "shot_0003_B.exr"), "-o", str(tmp_path / "cli.exr"),
                           "--preset", "fast", "--epochs", "2", "--warm-start-epochs", "1",
                           "--deterministic", "-v", "--no-temporal-history",
                           "--warm-start", str(tmp_path / "state_0002.sspcstate")],
                          check=True, timeout=240, capture_output=True, text=True)
    assert "temporal history" not in done.stdout + done.stderr
    assert not np.array_equal(pixels(tmp_path / "cli.exr"), pixels(tmp_path / "out_0003.exr"))


def test_without_a_vector_pass_the_command_says_why_there_is_no_history(sequence, sspc_cli):
    folder, _ = sequence
    done = subprocess.run([str(sspc_cli), str(folder / "shot_0003_A.exr"),
                           str(folder / "shot_0003_B.exr"), "-o", str(folder / "nohist.exr"),
                           "--preset", "fast", "--epochs", "2", "--warm-start-epochs", "1",
                           "--deterministic", "--warm-start", str(folder / "state_0002.sspcstate")],
                          check=True, timeout=240, capture_output=True, text=True)
    assert "no temporal history: the seed files have no Vector pass" in done.stdout + done.stderr
