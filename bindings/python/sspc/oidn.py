# SPDX-License-Identifier: GPL-3.0-or-later
"""OpenImageDenoise as the denoiser, for two noisy seed renders no denoiser has seen.

    python -m sspc.oidn SEED_A.exr SEED_B.exr -o corrected.exr [--preset auto] [options]

denoises each seed's noisy image with OIDN as Cycles does (denoise() below), corrects the pair
and writes the output by the rules of the `sspc` command, whose file route it runs
(sspc.correct_files(denoiser=denoise)): the passes chosen by Blender's names, every channel of
seed A kept and <ViewLayer>.SSPC added, written atomically, the inputs never touched. Every
option and request field of the command is a flag here too, spelled the same way
(python -m sspc.oidn --help). The default preset is auto: against an image as good as OIDN's
the fixed presets without the safety net are usually worse.

Needs pyoidn (pip install pyoidn; the project's .venv has it).
"""

import argparse
import sys

import numpy as np

from . import _sspc

PROGRAM = "python -m sspc.oidn"


def _pyoidn():
    try:
        import pyoidn
    except ImportError as e:
        raise ImportError("sspc.oidn needs pyoidn (OpenImageDenoise for Python): "
                          "pip install pyoidn") from e
    return pyoidn


def denoise(noisy, albedo=None, normal=None):
    """OIDN's RT filter as Cycles runs it by default: HDR, quality High, and the albedo and
    normal (when given) denoised on their own first and then passed as clean guides (Cycles'
    prefilter Accurate). Images H x W x 3, scene-linear; returns a new H x W x 3 float32
    array. Raises RuntimeError with OIDN's message when it fails."""
    pyoidn = _pyoidn()
    device = pyoidn.Device(pyoidn.OIDN_DEVICE_TYPE_CPU)
    device.commit()

    def run(inputs, **flags):
        out = np.empty_like(inputs[pyoidn.OIDN_IMAGE_COLOR if pyoidn.OIDN_IMAGE_COLOR in inputs
                                   else next(iter(inputs))])
        with pyoidn.Filter(device, pyoidn.OIDN_FILTER_TYPE_RT) as f:
            for name, image in inputs.items():
                f.set_image(name, image, pyoidn.OIDN_FORMAT_FLOAT3)
            f.set_image(pyoidn.OIDN_IMAGE_OUTPUT, out, pyoidn.OIDN_FORMAT_FLOAT3)
            for key, value in flags.items():
                f.set_bool(key, value)
            f.set_quality(pyoidn.OIDN_QUALITY_HIGH)
            f.commit()
            f.execute()
        error = device.get_error()
        if error:
            raise RuntimeError("OpenImageDenoise failed: %s" % (error,))
        return out

    rgb = lambda a: np.ascontiguousarray(np.asarray(a)[..., :3], dtype=np.float32)  # noqa: E731
    inputs = {pyoidn.OIDN_IMAGE_COLOR: rgb(noisy)}
    if albedo is not None:
        inputs[pyoidn.OIDN_IMAGE_ALBEDO] = run({pyoidn.OIDN_IMAGE_ALBEDO: rgb(albedo)})
        if normal is not None:  # OIDN takes a normal only with an albedo
            inputs[pyoidn.OIDN_IMAGE_NORMAL] = run({pyoidn.OIDN_IMAGE_NORMAL: rgb(normal)})
    return run(inputs, hdr=True, cleanAux=albedo is not None)


denoise.denoiser_name = "OpenImageDenoise (sspc.oidn)"  # what reports call it


def _flag(name):
    return "--" + name.replace("_", "-")


def _parser():
    p = argparse.ArgumentParser(
        prog=PROGRAM, description="Denoise two noisy seed renders with OpenImageDenoise (as "
        "Cycles does) and post-correct them: the sspc command's file route with OIDN as the "
        "denoiser.")
    p.add_argument("seed_a", metavar="SEED_A", help="multilayer EXR of seed A")
    p.add_argument("seed_b", metavar="SEED_B", help="multilayer EXR of seed B")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="the corrected EXR")
    p.add_argument("--preset", default="auto", choices=_sspc.presets(),
                   help="starting options (default: auto)")
    engine = p.add_argument_group("engine options (as the sspc command's)")
    for o in _sspc.option_table():
        if o["type"] == "bool":
            engine.add_argument(_flag(o["name"]), dest=o["name"], default=None,
                                action=argparse.BooleanOptionalAction, help=o["doc"])
        else:
            kind = {"int": int, "seed": int, "float": float}.get(o["type"], str)
            engine.add_argument(_flag(o["name"]), dest=o["name"], type=kind, default=None,
                                help=o["doc"])
    request = p.add_argument_group("passes and outputs (as the sspc command's)")
    for f in _sspc.request_fields():
        if f["name"] in ("output", "denoised_pass"):  # OIDN makes the denoised images
            continue
        if f["type"] == "flag":
            request.add_argument(_flag(f["name"]), dest=f["name"], action="store_true",
                                 default=None, help=f["doc"])
        else:
            request.add_argument(_flag(f["name"]), dest=f["name"],
                                 type=int if f["type"] == "count" else str, default=None,
                                 help=f["doc"])
    return p


def _progress_bar(quiet):
    if quiet or not sys.stderr.isatty():
        return None
    last = [None]

    def show(fraction, stage):
        text = "%3d %% %s" % (100 * fraction, stage)
        if text != last[0]:
            sys.stderr.write("\r" + text.ljust(40))
            sys.stderr.flush()
            last[0] = text
    return show


def main(argv=None):
    """The command line; returns the exit status (0, 1 on failure, 2 for bad arguments, 130
    when interrupted), as the sspc command does."""
    args = _parser().parse_args(argv)
    kwargs = {k: v for k, v in vars(args).items()
              if v is not None and k not in ("seed_a", "seed_b", "output", "preset")}
    try:
        _pyoidn()
        report = _sspc.correct_files(args.seed_a, args.seed_b, args.output, preset=args.preset,
                                     denoiser=denoise, progress=_progress_bar(args.quiet),
                                     **kwargs)
    except KeyboardInterrupt:
        print("\n%s: interrupted; nothing written" % PROGRAM, file=sys.stderr)
        return 130
    except (ValueError, TypeError) as e:
        print("%s: error: %s" % (PROGRAM, e), file=sys.stderr)
        return 2
    except (OSError, RuntimeError, ImportError, _sspc.Cancelled) as e:
        print("%s: error: %s" % (PROGRAM, e), file=sys.stderr)
        return 1
    sys.stdout.write(report.get("metrics_table", ""))
    if not args.quiet:
        if sys.stderr.isatty():
            sys.stderr.write("\r" + " " * 40 + "\r")
        for note in report.get("notes", []):
            print("%s: %s" % (PROGRAM, note), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
