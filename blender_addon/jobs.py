# SPDX-License-Identifier: GPL-3.0-or-later
"""Running sspc.correct_files() on a pair of seed files: in a worker thread (the UI) or in the
calling thread (background mode), with progress and cancellation.

The module releases the GIL while it computes and calls progress(fraction, stage) with the
GIL held; returning False cancels, and then nothing is written (the module writes the output
to a temporary file and renames it into place only when it is complete).
"""

import sys
import threading
import time

# Test and script hooks: callables (job, fraction, stage) -> False to cancel the job.
progress_hooks = []

_running = set()
_lock = threading.Lock()


class CorrectionJob:
    def __init__(self, module, seed_a, seed_b, output, options, label=""):
        self.module = module
        self.seed_a, self.seed_b, self.output = seed_a, seed_b, output
        self.options = dict(options)
        self.label = label
        self.fraction = 0.0
        self.stage = "starting"
        self.started = None
        self.finished = None
        self.report = None
        self.error = None
        self.cancelled = False
        self._cancel = threading.Event()
        self._done = threading.Event()
        self._thread = None
        self._printed = -1

    # -- state, readable from any thread

    @property
    def done(self):
        return self._done.is_set()

    def cancel(self):
        """Ask the correction to stop at its next progress report."""
        self._cancel.set()

    @property
    def cancel_requested(self):
        return self._cancel.is_set()

    def status_text(self):
        head = "SSPC %s" % self.label if self.label else "SSPC"
        if self.cancel_requested and not self.done:
            return "%s: cancelling ..." % head
        return "%s: %s %d%%" % (head, self.stage, int(round(self.fraction * 100)))

    # -- running

    def _progress(self, fraction, stage):
        self.fraction = min(max(float(fraction), 0.0), 1.0)
        self.stage = stage
        for hook in list(progress_hooks):
            if hook(self, self.fraction, stage) is False:
                self._cancel.set()
        if self.print_progress:
            pct = int(self.fraction * 100)
            if pct // 10 != self._printed // 10 or pct == 100 and self._printed != 100:
                self._printed = pct
                print("%s: %3d%% %s" % ("SSPC " + self.label if self.label else "SSPC",
                                        pct, stage), flush=True)
        return not self._cancel.is_set()

    print_progress = False

    def _run(self):
        self.started = time.monotonic()
        with _lock:
            _running.add(self)
        try:
            self.report = self.module.correct_files(
                self.seed_a, self.seed_b, self.output, progress=self._progress,
                **self.options)
        except self.module.Cancelled:
            self.cancelled = True
        except KeyboardInterrupt:
            self.cancelled = True
        except BaseException as e:  # reported to the main thread
            self.error = e
        finally:
            if self._cancel.is_set() and self.error is None:
                self.cancelled = True
            self.finished = time.monotonic()
            with _lock:
                _running.discard(self)
            self._done.set()

    def run(self, print_progress=True):
        """Runs in the calling thread (background mode): progress printed to stdout."""
        self.print_progress = print_progress
        self._run()
        return self

    def start(self):
        """Runs in a worker thread; poll done / fraction / stage from the main thread."""
        self._thread = threading.Thread(target=self._run, name="sspc-correction", daemon=True)
        self._thread.start()
        return self

    def join(self, timeout=None):
        if self._thread is not None:
            self._thread.join(timeout)
        return self.done

    @property
    def seconds(self):
        if self.started is None:
            return 0.0
        return (self.finished or time.monotonic()) - self.started


def running():
    with _lock:
        return list(_running)


def cancel_all(wait=5.0):
    """Cancels the running jobs (add-on disabled, Blender quitting) and waits a little."""
    jobs = running()
    for job in jobs:
        job.cancel()
    for job in jobs:
        job.join(wait)


def log(text):
    print("SSPC: " + text, file=sys.stdout, flush=True)
