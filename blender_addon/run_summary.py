# SPDX-License-Identifier: GPL-3.0-or-later
"""What a run did: the frames or files written, those skipped because their output existed,
whether it was cancelled, the denoiser route, and the last correction's report with its
reference-free error estimates. The operators report Summary.text(); last_summary keeps the
latest run's Summary for scripts and tests (an operator returns only a status set).
"""


class Summary:
    """What a run did (run_summary.last_summary keeps the latest, for scripts and tests)."""

    def __init__(self):
        self.written = []  # (frame, path)
        # What was done to the frames written ("rendered (seed A)": a farm's render task).
        self.action = "corrected"
        self.skipped = []  # (frame, path) that existed already
        self.cancelled = False
        self.route = None
        self.last_report = None  # report dict of the last sspc.correct_files()

    def text(self):
        frames = [f for f, _ in self.written if f is not None]
        if self.written and len(frames) < len(self.written):  # files corrected
            parts = ["wrote %s" % self.written[-1][1]]
        else:
            parts = ["%d frame%s %s" % (len(frames), "" if len(frames) == 1 else "s",
                                        self.action)]
            if self.written:
                parts[0] += " (last: %s)" % self.written[-1][1]
        if self.skipped:
            parts.append("%d skipped (output exists)" % len(self.skipped))
        if self.cancelled:
            parts.append("cancelled; nothing written for the frame in progress")
        estimate = self.estimate_text()
        if estimate:
            parts.append(estimate)
        return ", ".join(parts)

    def estimate_text(self):
        """The last frame's reference-free error estimates, labelled as such ("" if none)."""
        if not self.last_report:
            return ""
        layers = self.last_report.get("view_layers", [])
        if not layers or not layers[0].get("estimates", {}).get("valid"):
            return ""
        e = layers[0]["estimates"]
        return ("estimated relMSE of each half alone, no reference: denoised %s, output %s%s"
                % (estimate_value(e["denoised"]), estimate_value(e["output"]),
                   "" if e["held_out"] else " (in-sample)"))


def estimate_value(v):
    """One estimate. An unbiased estimate of an error smaller than its noise can come out below
    zero; "~0" says so instead of showing what reads like a negative error."""
    return "~0 (%.2g)" % v if v < 0 else "%.4g" % v


last_summary = None
