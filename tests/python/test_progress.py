# SPDX-License-Identifier: GPL-3.0-or-later
"""The progress callback: increasing fractions on the calling thread, cancellation by returning
False, exceptions raised in it, and Ctrl-C (KeyboardInterrupt) during a correction."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import sspc
from conftest import make_frame, run


def test_fractions_increase_from_0_to_1_with_stage_names(frame):
    calls = []
    run(frame, epochs=3, patch_size=16, patch_stride=16,
        progress=lambda fraction, stage: calls.append((fraction, stage)))
    fractions = [f for f, _ in calls]
    assert len(calls) >= 6
    assert fractions[0] == 0.0 and fractions[-1] == 1.0
    assert all(a <= b for a, b in zip(fractions, fractions[1:])), fractions
    assert len(set(fractions)) >= 5  # they really move
    stages = [s for _, s in calls]
    assert stages[:1] == ["preparing"] and "training" in stages and stages[-1] == "done"
    assert "warm-up" in stages and "epoch 3/3" in stages and "inference" in stages
    assert all(isinstance(s, str) for s in stages)


def test_callback_runs_on_the_calling_thread(frame):
    idents = set()
    caller = {}

    def work():
        caller["ident"] = threading.get_ident()
        run(frame, progress=lambda fraction, stage: idents.add(threading.get_ident()))

    work()
    assert idents == {threading.get_ident()}
    idents.clear()
    worker = threading.Thread(target=work)
    worker.start()
    worker.join()
    assert idents == {caller["ident"]} and caller["ident"] != threading.get_ident()


def test_none_and_true_continue(frame):
    reference, _ = run(frame)
    for answer in (None, True, 1):
        image, _ = run(frame, progress=lambda fraction, stage, a=answer: a)
        assert np.array_equal(image, reference)


def test_returning_false_cancels_at_once(frame):
    calls = []

    def stop(fraction, stage):
        calls.append(stage)
        return False

    with pytest.raises(sspc.Cancelled, match="cancelled"):
        run(frame, epochs=50, progress=stop)
    assert calls == ["preparing"]  # no call after the one that cancelled


def test_cancelling_a_long_run_midway_is_prompt():
    frame = make_frame(64, 64)
    started = time.perf_counter()
    calls = []

    def stop_after_a_few(fraction, stage):
        calls.append(fraction)
        return len(calls) < 5

    with pytest.raises(sspc.Cancelled):
        run(frame, epochs=100_000, patch_size=16, patch_stride=16, progress=stop_after_a_few)
    assert len(calls) == 5
    assert time.perf_counter() - started < 30  # 100000 epochs would take hours


def test_cancelled_is_an_exception_of_the_sspc_module():
    assert issubclass(sspc.Cancelled, Exception)
    assert not issubclass(sspc.Cancelled, (ValueError, OSError))
    assert sspc.Cancelled.__module__ == "sspc"


def test_an_exception_in_the_callback_cancels_and_propagates(frame):
    class Boom(RuntimeError):
        pass

    calls = []

    def explode(fraction, stage):
        calls.append(stage)
        if len(calls) == 2:
            raise Boom("from the callback")

    with pytest.raises(Boom, match="from the callback"):
        run(frame, epochs=50, progress=explode)
    assert len(calls) == 2


def test_keyboard_interrupt_raised_in_the_callback_propagates(frame):
    def interrupt(fraction, stage):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(frame, epochs=50, progress=interrupt)


def send_sigint_soon(delay):
    """SIGINT to this process after `delay` seconds, from another thread (as Ctrl-C would)."""
    timer = threading.Timer(delay, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_cancels_a_run_with_a_callback_and_raises_keyboard_interrupt():
    frame = make_frame(64, 64)
    calls = []

    def arm_on_first_call(fraction, stage):
        if not calls:
            send_sigint_soon(0.2)  # arrives while the engine computes, GIL released
        calls.append(stage)

    started = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        run(frame, epochs=100_000, patch_size=16, patch_stride=16, progress=arm_on_first_call)
    assert time.perf_counter() - started < 30
    assert len(calls) >= 1


def test_ctrl_c_cancels_a_run_without_a_callback():
    frame = make_frame(64, 64)
    started = time.perf_counter()
    timer = send_sigint_soon(0.3)
    try:
        with pytest.raises(KeyboardInterrupt):
            run(frame, epochs=100_000, patch_size=16, patch_stride=16)
    finally:
        timer.join()
    assert 0.25 < time.perf_counter() - started < 30


def test_correct_files_is_asked_while_loading_and_a_cancel_there_writes_nothing(
        example_data, tmp_path):
    stages = []

    def stop_at_once(fraction, stage):
        stages.append((fraction, stage))
        return False

    out = tmp_path / "corrected.exr"
    with pytest.raises(sspc.Cancelled):
        sspc.correct_files(example_data / "example_A.exr", example_data / "example_B.exr", out,
                           preset="fast", progress=stop_at_once)
    assert stages == [(0.0, "loading")]  # asked while the first file was read
    assert list(tmp_path.iterdir()) == []


def test_correct_files_is_asked_inside_each_read_not_only_between(example_data, tmp_path):
    stages = []
    sspc.correct_files(example_data / "example_A.exr", example_data / "example_B.exr",
                       tmp_path / "corrected.exr", preset="fast", epochs=1,
                       progress=lambda fraction, stage: stages.append(stage) or True)
    reads = 1 + 2 * 4  # seed A whole (the output's base), then noisy, denoised, albedo, normal
    assert stages.count("loading") > reads, stages.count("loading")


def test_correct_files_is_asked_while_writing_and_a_cancel_there_writes_nothing(
        example_data, tmp_path):
    stages = []

    def stop_when_writing(fraction, stage):
        stages.append(stage)
        return stage != "writing"

    out = tmp_path / "corrected.exr"
    with pytest.raises(sspc.Cancelled):
        sspc.correct_files(example_data / "example_A.exr", example_data / "example_B.exr", out,
                           preset="fast", epochs=1, progress=stop_when_writing)
    assert stages[-1] == "writing" and stages.count("writing") == 1, stages[-3:]
    assert list(tmp_path.iterdir()) == []
