# SPDX-License-Identifier: GPL-3.0-or-later
import numpy.typing as npt

def relmse(x: npt.ArrayLike, ref: npt.ArrayLike) -> float:
    """Relative MSE: mean over pixels and RGB of (x - ref)^2 / (mean_rgb(ref)^2 + 1e-2)."""

def mse(x: npt.ArrayLike, ref: npt.ArrayLike) -> float:
    """Mean squared error over pixels and RGB."""

def psnr(x: npt.ArrayLike, ref: npt.ArrayLike) -> float:
    """PSNR in dB with peak 1."""

def smape(x: npt.ArrayLike, ref: npt.ArrayLike) -> float:
    """Symmetric MAPE: mean of |x - ref| / (|x| + |ref| + 1e-2)."""

def temporal_relmse(
    x: npt.ArrayLike, x_prev: npt.ArrayLike, ref: npt.ArrayLike, ref_prev: npt.ArrayLike
) -> float:
    """Temporal relMSE: relmse(x - x_prev, ref - ref_prev), the frame-to-frame differences."""

__all__ = ["relmse", "mse", "psnr", "smape", "temporal_relmse"]
