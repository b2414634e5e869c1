# SPDX-License-Identifier: GPL-3.0-or-later
"""sspc: self-supervised post-correction of denoised Monte Carlo renders.

Back, Hua, Hachisuka, Moon, "Self-Supervised Post-Correction for Monte Carlo Denoising",
SIGGRAPH 2022. Render a frame as two independent halves A and B (two seeds, half the samples
each), denoise each, and let sspc train a small network on this frame alone that removes
the denoiser's bias; no reference and no pre-trained weights.

    import sspc
    image, report = sspc.correct(noisy_a, noisy_b, denoised_a, denoised_b,
                                 albedo_a=albedo_a, albedo_b=albedo_b,
                                 normal_a=normal_a, normal_b=normal_b, preset="fast")
    sspc.correct_files("seed_A.exr", "seed_B.exr", "corrected.exr", preset="fast")

correct()        NumPy arrays in, a corrected H x W x 3 float32 array and a report dict out
correct_files()  the `sspc` command's file route (Blender multilayer EXRs) in-process
ModelState       the network a frame trained: report["model_state"], correct(warm_start=)
Options          every option; presets() lists the presets, preset(name) gives one
option_table()   every option's name, type, range and doc (request_fields(), buffer_kinds():
                 correct_files()' other keywords and the kinds of image)
metrics          relmse(), mse(), psnr(), smape() of the core
Cancelled        raised when a progress callback returned False
"""

import os as _os
import re as _re

try:
    from ._sspc import (
        Cancelled,
        ModelState,
        Options,
        __version__,
        buffer_kinds,
        correct,
        correct_files,
        option_table,
        preset,
        presets,
        request_fields,
    )
except ImportError as _error:
    # The loader's own message ("libX.so.1: cannot open shared object file") names neither
    # the module that needed it nor the remedy.
    _missing = _re.search(r"([^\s:/]+\.so[.\d]*): cannot open shared object", str(_error))
    if _missing is None:
        raise
    _here = _os.path.dirname(_os.path.abspath(__file__))
    _libs = _os.path.join(_os.path.dirname(_here), "sspc.libs")
    if _os.path.isdir(_libs):  # a wheel: auditwheel bundled its libraries there
        _remedy = ("it is missing from the wheel's bundled libraries in %s: reinstall the "
                   "sspc wheel (pip install --force-reinstall WHEEL)" % _libs)
    else:
        _remedy = "install that library or rebuild the module (CMake target sspc_python)"
    raise ImportError("sspc: the compiled module in %s cannot load the shared library %s; %s"
                      % (_here, _missing.group(1), _remedy), name=__name__) from _error
from . import metrics  # noqa: E402 (after the module: metrics imports from it)

__all__ = [
    "Cancelled",
    "ModelState",
    "Options",
    "__version__",
    "buffer_kinds",
    "correct",
    "correct_files",
    "metrics",
    "option_table",
    "preset",
    "presets",
    "request_fields",
]
