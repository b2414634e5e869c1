# SPDX-License-Identifier: GPL-3.0-or-later
"""Image error metrics of the sspc core, so that Python reports the figures every tool reports.

Each function takes two float arrays H x W x C (C >= 3; the first three channels are
compared; float16 and float64 are converted) of one size (temporal_relmse: four, two frames of
an animation and their references) and returns a float; ValueError for other shapes or sizes.
"""

from ._sspc import metrics as _metrics

relmse = _metrics.relmse
mse = _metrics.mse
psnr = _metrics.psnr
smape = _metrics.smape
temporal_relmse = _metrics.temporal_relmse

__all__ = ["relmse", "mse", "psnr", "smape", "temporal_relmse"]
