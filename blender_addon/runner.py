# SPDX-License-Identifier: GPL-3.0-or-later
"""A run of the add-on, frame by frame: step() does the next piece of work.

One frame: pick the denoiser route (denoiser_route.py), compute the output path and a private
folder beside it (output_paths.py), render the two seed halves into it (seed_render.py; every
scene setting that is changed is restored afterwards), run the correction (jobs.py), then
load the result (result_image.py) and clean up; run_summary.py records what was done.

The operators drive a run from a modal timer in the UI (the correction runs in a worker
thread, the scene is restored before it starts, so Blender stays usable), and to the end in
one go in background mode, the command-line entry and scripts (progress printed).
"""

import collections
import os

from . import (backend, blender_version, correction_options, denoiser_route, jobs, output_paths,
               result_image, run_summary, seed_render)
from .errors import SSPCError

RUNNING, FINISHED = "RUNNING", "FINISHED"


def frame_list(scene, frame_start=None, frame_end=None):
    """The frames of a FramesRun over the scene's range (a negative bound: the scene's)."""
    start = scene.frame_start if frame_start is None or frame_start < 0 else frame_start
    end = scene.frame_end if frame_end is None or frame_end < 0 else frame_end
    if end < start:
        raise SSPCError("Empty frame range %d-%d" % (start, end))
    return list(range(start, end + 1, max(1, scene.frame_step)))


def _failure(what, error):
    if isinstance(error, SSPCError):
        return error
    return SSPCError("%s failed: %s" % (what, error))


class _Run:
    def __init__(self, settings):
        problem = blender_version.unsupported()
        if problem:
            raise SSPCError(problem)
        warning = blender_version.untested()
        if warning:
            jobs.log("warning: " + warning)
        self.settings = settings
        self.module = None  # subclasses check their inputs first, then load_module()
        self.summary = run_summary.Summary()
        run_summary.last_summary = self.summary
        self.job = None
        self.plan = None
        self.cancel_requested = False
        self.log = jobs.log

    def load_module(self):
        self.module = backend.get()

    # -- for the status bar

    def status_text(self):
        if self.job is not None:
            return self.job.status_text()
        return "SSPC: working ..."

    @property
    def fraction(self):
        return self.job.fraction if self.job is not None else 0.0

    # -- control

    def cancel(self):
        self.cancel_requested = True
        if self.job is not None:
            self.job.cancel()

    def abort(self):
        """Stops everything now (error, add-on disabled): waits for the worker, cleans up."""
        self.cancel()
        if self.job is not None:
            self.job.join(30.0)
            self.job = None
        if self.plan is not None:
            self.plan.cleanup()
            self.plan = None

    def run_to_end(self):
        """Everything in the calling thread (background mode)."""
        try:
            while self.step(sync=True) != FINISHED:
                pass
        except BaseException:
            self.abort()
            raise
        return self.summary

    def _start_job(self, seed_a, seed_b, output, options, label, sync):
        self.job = jobs.CorrectionJob(self.module, seed_a, seed_b, output, options, label)
        if self.cancel_requested:
            self.job.cancel()
        if sync:
            self.job.run(print_progress=True)
        else:
            self.job.start()

    def _take_job(self, what):
        """The finished job's outcome: True when it wrote its output."""
        job, self.job = self.job, None
        if job.cancelled:
            self.summary.cancelled = True
            self.log("%s cancelled; nothing written" % what)
            return False
        if job.error is not None:
            if isinstance(job.error, KeyboardInterrupt):
                raise job.error
            raise _failure("Correction of %s" % what, job.error)
        self.summary.last_report = job.report
        self.log("%s corrected in %.1f s: %s" % (what, job.seconds, job.output))
        estimate = self.summary.estimate_text()
        if estimate:
            self.log("%s: %s" % (what, estimate))
        return True


#: The tasks of a farm's job graph (farm.py), each a FramesRun stage: render one half of each
#: frame and keep it beside the output, or correct the kept halves. None: the whole frame.
RENDER_STAGES = output_paths.HALVES
CORRECT_STAGE = "correct"
STAGES = RENDER_STAGES + (CORRECT_STAGE,)


class FramesRun(_Run):
    """Render two seeds per frame, correct, write the EXR; frames whose output exists are
    skipped unless overwrite. `stage` runs one task of a farm's job graph instead (STAGES):
    "A"/"B" renders that half of each frame to its kept path (skipped when it is there), and
    "correct" corrects the kept halves and removes them (unless Keep Seed Renders)."""

    def __init__(self, scene, view_layer, frames, overwrite=None, stage=None):
        super().__init__(scene.sspc)
        if stage is not None and stage not in STAGES:
            raise SSPCError("Unknown stage %r (have: %s)" % (stage, ", ".join(STAGES)))
        self.scene = scene
        self.view_layer = view_layer
        self.stage = stage
        self.overwrite = self.settings.overwrite if overwrite is None else bool(overwrite)
        self.route = denoiser_route.choose_route(scene, view_layer)
        self.summary.route = self.route.text
        self.view_layers = denoiser_route.corrected_view_layers(scene, view_layer, self.route)
        # Each corrected layer gets its SSPC pass ("all": every layer of the seed files).
        self.options = correction_options.correction_options(
            self.settings, view_layer.name if self.view_layers == [view_layer] else "all")
        self.queue = collections.deque(frames)
        self.frames = list(frames)
        if stage in RENDER_STAGES:
            self.summary.action = "rendered (seed %s)" % stage
        else:
            self.load_module()
        self.log("denoiser: %s" % self.route.text)
        if len(self.view_layers) > 1:
            self.log("view layers: %s" % ", ".join(vl.name for vl in self.view_layers))

    def status_text(self):
        text = super().status_text()
        if len(self.frames) > 1:
            done = len(self.summary.written) + len(self.summary.skipped)
            text += " (frame %d of %d)" % (min(done + 1, len(self.frames)), len(self.frames))
        return text

    def step(self, sync=False):
        if self.job is not None:
            if not self.job.done:
                return RUNNING
            self._finish_frame()
        while self.queue and not self.cancel_requested:
            frame = self.queue.popleft()
            output = output_paths.output_path(self.scene, self.settings, frame)
            if os.path.exists(output) and not self.overwrite:
                self.summary.skipped.append((frame, output))
                self.log("frame %d: %s exists, skipped" % (frame, output))
                continue
            if self.stage in RENDER_STAGES:
                self._render_half(frame, output)
                if sync:
                    continue
                return RUNNING
            self.plan = output_paths.FramePlan(frame, output, self.route,
                                               kept_seeds=self.stage == CORRECT_STAGE)
            for path in self.plan.removed_debris:
                self.log("removed %s, left by an interrupted run" % path)
            try:
                if self.stage == CORRECT_STAGE:
                    self._check_kept_seeds()
                else:
                    seed_render.render_seeds(self.scene, self.view_layers, self.settings,
                                             self.plan, log=self.log,
                                             vector=self._uses_history())
                self._start_job(self.plan.seed_a, self.plan.seed_b, output,
                                self._frame_options(frame, output), "frame %d" % frame, sync)
            except BaseException:
                self.abort()
                raise
            if sync:
                self._finish_frame()
            return RUNNING
        self._complete()
        return FINISHED

    def _uses_history(self):
        """Whether the frames are warm-started with the temporal history (which needs the
        Vector pass rendered)."""
        return (self.settings.warm_start and self.settings.temporal_history and
                len(self.frames) >= 2)

    def _frame_options(self, frame, output):
        """The correction options of `frame`: with Warm Start in a range of frames, it saves
        its networks beside its output and starts from those of the frame before it in the
        range (so that a resumed range gives the frames of an uninterrupted one); the range's
        first frame starts from scratch, so a farm task's frames do not depend on others'."""
        options = dict(self.options)
        if not self.settings.warm_start or len(self.frames) < 2:
            return options
        options["save_state"] = output_paths.state_path(output)
        index = self.frames.index(frame)
        if index > 0:
            before = self.frames[index - 1]
            state = output_paths.state_path(
                output_paths.output_path(self.scene, self.settings, before))
            if os.path.isfile(state):
                options["warm_start"] = state
            else:
                self.log("frame %d: no saved correction of frame %d (%s): trains from scratch"
                         % (frame, before, state))
        return options

    def _render_half(self, frame, output):
        """Stage "A"/"B": renders that half of `frame` beside `output`, unless it is there."""
        kept = output_paths.seed_keep_paths(output)[RENDER_STAGES.index(self.stage)]
        if os.path.exists(kept) and not self.overwrite:
            self.summary.skipped.append((frame, kept))
            self.log("frame %d: %s exists, skipped" % (frame, kept))
            return
        self.plan = output_paths.FramePlan(frame, output, self.route)
        for path in self.plan.removed_debris:
            self.log("removed %s, left by an interrupted run" % path)
        try:
            seed_render.render_seeds(self.scene, self.view_layers, self.settings, self.plan,
                                     log=self.log, halves=(self.stage,),
                                     vector=self._uses_history())
            self.plan.keep_seeds(halves=(self.stage,))
        finally:
            self.plan.cleanup()
            self.plan = None
        self.summary.written.append((frame, kept))
        self.log("frame %d: rendered %s" % (frame, kept))

    def _check_kept_seeds(self):
        missing = [p for p in (self.plan.seed_a, self.plan.seed_b) if not os.path.isfile(p)]
        if missing:
            raise SSPCError("Frame %d: no seed render %s (its render task has not completed)"
                            % (self.plan.frame, " or ".join(missing)))

    def _finish_frame(self):
        plan = self.plan
        try:
            if self._take_job("frame %d" % plan.frame):
                self.summary.written.append((plan.frame, plan.output))
                if self.settings.keep_seeds:
                    plan.keep_seeds()
                elif plan.kept_seeds:
                    plan.remove_kept_seeds()
            else:
                self.queue.clear()
        finally:
            plan.cleanup()
            self.plan = None

    def _complete(self):
        if self.summary.written and self.stage not in RENDER_STAGES:
            result_image.load_result(self.scene, self.settings, self.summary.written[-1][1],
                                     self.view_layer.name)
        self.log(self.summary.text())


class FilesRun(_Run):
    """Correct two existing seed files (renders made elsewhere)."""

    def __init__(self, scene, seed_a, seed_b, output, view_layer=""):
        super().__init__(scene.sspc)
        self.scene = scene
        for name, path in (("Seed A", seed_a), ("Seed B", seed_b), ("Output", output)):
            if not path.strip():
                raise SSPCError("%s: no file given" % name)
        self.seed_a = os.path.abspath(bpy_abspath(seed_a))
        self.seed_b = os.path.abspath(bpy_abspath(seed_b))
        self.output = os.path.abspath(bpy_abspath(output))
        for name, path in (("Seed A", self.seed_a), ("Seed B", self.seed_b)):
            if not os.path.isfile(path):
                raise SSPCError("%s: no such file %s" % (name, path))
        self.view_layer = view_layer or None
        self.options = correction_options.correction_options(self.settings, self.view_layer)
        self._started = False
        self.load_module()

    def step(self, sync=False):
        if self.job is not None:
            if not self.job.done:
                return RUNNING
            if self._take_job(os.path.basename(self.output)):
                self.summary.written.append((None, self.output))
                result_image.load_result(self.scene, self.settings, self.output,
                                         self.view_layer or "")
            self.log(self.summary.text())
            return FINISHED
        if self._started or self.cancel_requested:
            return FINISHED
        self._started = True
        out_dir = os.path.dirname(self.output)
        try:
            os.makedirs(out_dir, exist_ok=True)
        except OSError as e:
            raise SSPCError("Cannot create the output folder %s: %s" % (out_dir, e))
        self._start_job(self.seed_a, self.seed_b, self.output, self.options,
                        os.path.basename(self.output), sync)
        return self.step(sync) if sync else RUNNING


def bpy_abspath(path):
    import bpy
    return bpy.path.abspath(path)
