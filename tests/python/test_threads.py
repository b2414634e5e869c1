# SPDX-License-Identifier: GPL-3.0-or-later
"""The GIL is released while the engine computes: a thread running correct() leaves the main
thread free to run Python code, and two corrections can run at once."""

import threading
import time

import numpy as np

from conftest import make_frame, run

#: A correction of a few tenths of a second at least, on one thread.
LONGER = dict(epochs=100, patch_size=16, patch_stride=16, threads=1)


def test_main_thread_keeps_running_python_while_a_thread_corrects():
    frame = make_frame(64, 64)
    result = {}

    def work():
        started = time.perf_counter()
        result["image"], result["report"] = run(frame, **LONGER)
        result["seconds"] = time.perf_counter() - started

    worker = threading.Thread(target=work)
    iterations, longest_pause = 0, 0.0
    last = time.perf_counter()
    worker.start()
    while worker.is_alive():  # plain Python bytecode: needs the GIL for every step
        now = time.perf_counter()
        longest_pause = max(longest_pause, now - last)
        last = now
        iterations += 1
    worker.join()

    seconds = result["seconds"]
    assert result["image"].shape == (64, 64, 3)
    assert seconds > 0.1, "the correction was too short to tell"
    assert iterations > 1000
    # Holding the GIL would stop this loop for the whole correction.
    assert longest_pause < 0.5 * seconds, (longest_pause, seconds, iterations)


def test_progress_callbacks_of_a_background_run_interleave_with_the_main_thread():
    frame = make_frame(64, 64)
    main_counter = [0]
    seen = []

    def progress(fraction, stage):
        seen.append(main_counter[0])

    worker = threading.Thread(target=lambda: run(frame, progress=progress, **LONGER))
    worker.start()
    while worker.is_alive():
        main_counter[0] += 1
    worker.join()
    assert len(seen) > 10
    assert seen[-1] > seen[0]  # the main thread ran between the callbacks


def test_two_threads_correct_at_once_with_the_results_of_one_at_a_time():
    frames = [make_frame(32, 32, seed=s) for s in (1, 2)]
    expected = [run(f)[0] for f in frames]
    results = [None, None]

    def work(i):
        results[i] = run(frames[i])[0]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for got, want in zip(results, expected):
        assert np.array_equal(got, want)
