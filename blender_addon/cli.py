# SPDX-License-Identifier: GPL-3.0-or-later
"""Command-line entry of the sspc add-on, for render farms and scripts.

    blender -b scene.blend -P blender_addon/cli.py -- --frames 1-10 [options]
    blender -b -P blender_addon/cli.py -- --seed-a A.exr --seed-b B.exr -o OUT.exr [options]

    blender -b scene.blend -P blender_addon/cli.py -- --slurm DIR --frames 1-100 [--submit]

The first form renders each frame twice (two seeds, half the samples each), post-corrects it
and writes one multilayer EXR per frame to the scene's output path (or --output), numbered
like Blender's own output; frames whose output exists are skipped unless --overwrite, so a
killed job resumes where it stopped. The second corrects two existing seed files. The third
writes the frames as a Slurm job graph (farm.py) whose tasks run this script with --stage.

Options left out keep the scene's add-on settings (Properties > Render > Sampling > Render
> Denoise > Self-Supervised Post-Correction, saved in the .blend). Uses the enabled add-on
when there is one, else imports this folder as a package. Exit status: 0 done, 1 error,
2 usage error, 130 cancelled (Ctrl-C).
"""

import argparse
import importlib
import os
import sys

import bpy


def load_addon():
    """The add-on package: the enabled one, else this folder imported and registered."""
    if hasattr(bpy.types, "SSPC_OT_render_frame"):
        for mod in list(sys.modules.values()):
            info = getattr(mod, "bl_info", None)
            if (isinstance(info, dict) and info.get("name", "").endswith("(sspc)")
                    and hasattr(mod, "runner")):
                return mod
    here = os.path.dirname(os.path.abspath(__file__))
    parent, name = os.path.split(here)
    if name == "sspc":
        raise SystemExit("sspc: error: the add-on folder must not be named 'sspc' (that is "
                         "the Python module's name); rename it, e.g. to sspc_blender")
    if parent not in sys.path:
        sys.path.insert(0, parent)
    pkg = importlib.import_module(name)
    pkg.register()
    return pkg


def parse_frames(spec):
    frames = []
    for part in spec.split(","):
        part = part.strip()
        if not part:
            continue
        step = 1
        if ":" in part:
            part, step_text = part.split(":", 1)
            step = int(step_text)
            if step < 1:
                raise ValueError("step must be >= 1")
        if "-" in part[1:]:
            i = part.index("-", 1)
            start, end = int(part[:i]), int(part[i + 1:])
            if end < start:
                raise ValueError("empty range %s" % part)
            frames += range(start, end + 1, step)
        else:
            frames.append(int(part))
    if not frames:
        raise ValueError("no frames")
    seen = set()
    return [f for f in frames if not (f in seen or seen.add(f))]


def add_option_argument(group, addon, name):
    """--NAME for module option `name`: its type and help from the module's option table."""
    option = addon.option_table.OPTIONS[name]
    flag = "--" + name.replace("_", "-")
    if option["type"] == "bool":
        group.add_argument(flag, action=argparse.BooleanOptionalAction, help=option["doc"])
    elif option["type"] == "setting":
        group.add_argument(flag, choices=[item[0] for item in addon.properties.SETTING_ITEMS],
                           help=option["doc"])
    else:
        group.add_argument(flag, type=float if option["type"] == "float" else int,
                           help=option["doc"])


def parse_args(argv, addon):
    p = argparse.ArgumentParser(
        prog="blender -b FILE.blend -P blender_addon/cli.py --",
        description="Render post-corrected frames (or correct two seed files) with sspc.")
    p.add_argument("--frames", metavar="LIST",
                   help="frames to render, e.g. 1-10, 5, 1,3,7-9 or 1-100:10 "
                        "(default: the scene's current frame)")
    p.add_argument("--scene", help="scene name (default: the active scene)")
    p.add_argument("--view-layer", help="view layer to correct (default: the active one)")
    p.add_argument("--output", metavar="PATTERN",
                   help="output path pattern ('#' for frame digits; default: the scene's "
                        "render output path)")
    p.add_argument("--overwrite", action="store_true",
                   help="redo frames whose output exists (default: skip them)")
    p.add_argument("--keep-seeds", action="store_true",
                   help="keep the two seed renders beside each output")
    p.add_argument("--warm-start", action=argparse.BooleanOptionalAction,
                   help="each frame of the range starts from the correction of the frame "
                        "before, saved beside its output (default: the scene's setting, on)")
    g = p.add_argument_group("correction (default: the scene's add-on settings)")
    g.add_argument("--preset", choices=list(addon.option_table.PRESETS))
    for name in addon.properties.ENGINE_OPTIONS:  # the module's options, as the panel has them
        add_option_argument(g, addon, name)
    g.add_argument("--visibility-pass", choices=("none", "AO"))
    g.add_argument("--replace-combined", action="store_true",
                   help="also write the result into <ViewLayer>.Combined")
    g.add_argument("--module-path", metavar="DIR",
                   help="folder holding the sspc Python package (e.g. <build>/python)")
    s = p.add_argument_group("render farm: a Slurm job graph of the frames (farm.py)")
    s.add_argument("--slurm", metavar="DIR",
                   help="write the job graph of --frames (default: the scene's frame range) "
                        "into DIR instead of rendering: render_A/B.sbatch, correct.sbatch, "
                        "submit.sh")
    s.add_argument("--submit", action="store_true", help="also run DIR/submit.sh (sbatch)")
    s.add_argument("--chunk", type=int, default=1, metavar="N",
                   help="frames per task (default 1)")
    s.add_argument("--partition", default="", help="sbatch --partition (default: the "
                                                   "cluster's)")
    s.add_argument("--time", default="", metavar="LIMIT",
                   help="sbatch --time of every task, e.g. 30 or 02:00:00")
    s.add_argument("--mem", default="", metavar="SIZE", help="sbatch --mem, e.g. 8G")
    s.add_argument("--cpus-per-task", type=int, default=0, metavar="N",
                   help="sbatch --cpus-per-task; Blender then renders with N threads")
    s.add_argument("--blender", metavar="PATH",
                   help="the Blender executable on the nodes (default: this one)")
    s.add_argument("--stage", choices=addon.runner.STAGES,
                   help="one task of a job graph: render seed A or B of --frames beside "
                        "their outputs, or correct those seed renders")
    f = p.add_argument_group("existing seed files instead of rendering")
    f.add_argument("--seed-a", metavar="A.exr")
    f.add_argument("--seed-b", metavar="B.exr")
    f.add_argument("-o", "--corrected", metavar="OUT.exr",
                   help="the corrected EXR (with --seed-a/--seed-b)")
    args = p.parse_args(argv)
    files = (args.seed_a, args.seed_b, args.corrected)
    if any(files) and not all(files):
        p.error("--seed-a, --seed-b and -o go together")
    for name in addon.properties.ENGINE_OPTIONS:
        option, value = addon.option_table.OPTIONS[name], getattr(args, name)
        if value is None or isinstance(value, (bool, str)):
            continue
        low, high = option["min"], option["max"]
        if (low is not None and value < low) or (high is not None and value > high):
            p.error("--%s %s: must be in [%s, %s]" % (name.replace("_", "-"), value, low,
                                                      "inf" if high is None else high))
    if all(files) and args.frames:
        p.error("--frames renders; it does not go with --seed-a/--seed-b")
    check_farm_args(p, args, addon, all(files))
    if args.frames:
        try:
            args.frame_list = parse_frames(args.frames)
        except ValueError as e:
            p.error("--frames %s: %s" % (args.frames, e))
    else:
        args.frame_list = None
    return args


def check_farm_args(p, args, addon, seed_files):
    """Usage errors of --slurm and --stage (p.error exits)."""
    if args.slurm and (seed_files or args.stage):
        p.error("--slurm writes a job graph of frames; it does not go with %s"
                % ("--stage" if args.stage else "--seed-a/--seed-b"))
    if (args.slurm or args.stage) and args.overwrite:
        p.error("--overwrite does not go with %s: a resubmitted graph redoes only what is "
                "missing; delete the outputs to redo them"
                % ("--slurm" if args.slurm else "--stage"))
    if args.stage and seed_files:
        p.error("--stage runs a task of a job graph; it does not go with --seed-a/--seed-b")
    if not args.slurm:
        given = [flag for flag, value, default in farm_flags(args) if value != default]
        if given:
            p.error("%s: only with --slurm" % ", ".join(given))
        return
    try:
        addon.farm.check_settings(args.chunk, args.partition, args.time, args.mem,
                                  args.cpus_per_task)
    except addon.errors.SSPCError as e:
        p.error(str(e))


def farm_flags(args):
    """(flag, value, default) of the options that only --slurm uses."""
    return [("--submit", args.submit, False), ("--chunk", args.chunk, 1),
            ("--partition", args.partition, ""), ("--time", args.time, ""),
            ("--mem", args.mem, ""), ("--cpus-per-task", args.cpus_per_task, 0),
            ("--blender", args.blender, None)]


def option_overrides(args, addon):
    """The correction options given on this command line, as flags for the farm's tasks."""
    flags = []
    if args.preset:
        flags += ["--preset", args.preset]
    for name in addon.properties.ENGINE_OPTIONS:
        value, flag = getattr(args, name), "--" + name.replace("_", "-")
        if isinstance(value, bool):
            flags.append(flag if value else "--no-" + flag[2:])
        elif value is not None:
            flags += [flag, str(value)]
    if args.visibility_pass:
        flags += ["--visibility-pass", args.visibility_pass]
    for flag in ("replace_combined", "keep_seeds"):
        if getattr(args, flag):
            flags.append("--" + flag.replace("_", "-"))
    if args.warm_start is not None:
        flags.append("--warm-start" if args.warm_start else "--no-warm-start")
    return flags


def write_job_graph(scene, view_layer, args, addon):
    """--slurm: writes (and with --submit submits) the job graph; returns the exit status."""
    frames = args.frame_list or addon.runner.frame_list(scene)
    submit = addon.farm.write_scene_graph(
        scene, view_layer, args.slurm, frames, option_overrides(args, addon), chunk=args.chunk,
        partition=args.partition, time_limit=args.time, memory=args.mem,
        cpus_per_task=args.cpus_per_task, blender=args.blender or "")
    print("sspc: wrote the job graph of %d frame%s: %s"
          % (len(frames), "" if len(frames) == 1 else "s", submit), flush=True)
    if args.submit:
        print(addon.farm.submit(submit), flush=True)
    return 0


def apply_settings(settings, args, addon):
    if args.preset:
        settings.preset = args.preset.upper()
    tuning = addon.properties.TUNING_OPTIONS
    if any(getattr(args, name) is not None for name in tuning):
        effective = settings.effective()
        settings.use_custom = True
        for name in tuning:
            value = getattr(args, name)
            setattr(settings, name, effective[name] if value is None else value)
    for name in addon.properties.ENGINE_OPTIONS:
        if name not in tuning and getattr(args, name) is not None:
            setattr(settings, name, getattr(args, name))
    if args.visibility_pass:
        settings.visibility_pass = "AO" if args.visibility_pass == "AO" else "NONE"
    if args.replace_combined:
        settings.output_mode = "REPLACE_COMBINED"
    if args.output:
        settings.output_path = args.output
    if args.overwrite:
        settings.overwrite = True
    if args.keep_seeds:
        settings.keep_seeds = True
    if args.warm_start is not None:
        settings.warm_start = args.warm_start
    settings.load_image = False  # nothing to show in background mode


def main(argv):
    addon = load_addon()
    args = parse_args(argv, addon)
    if args.module_path:
        addon.backend.add_folder(args.module_path)
        addon.backend.forget()
    scene = bpy.data.scenes.get(args.scene) if args.scene else bpy.context.scene
    if scene is None:
        print("sspc: error: no scene %r" % args.scene, file=sys.stderr)
        return 1
    if args.view_layer:
        view_layer = scene.view_layers.get(args.view_layer)
        if view_layer is None:
            print("sspc: error: scene %s has no view layer %r" % (scene.name, args.view_layer),
                  file=sys.stderr)
            return 1
    else:
        view_layer = (bpy.context.view_layer if bpy.context.scene == scene
                      else scene.view_layers[0])
    apply_settings(scene.sspc, args, addon)
    try:
        if args.slurm:
            return write_job_graph(scene, view_layer, args, addon)
        if args.seed_a:
            run = addon.runner.FilesRun(scene, args.seed_a, args.seed_b, args.corrected,
                                        args.view_layer or "")
        else:
            frames = args.frame_list or [scene.frame_current]
            # A farm task never redoes what exists, whatever the .blend's Overwrite says:
            # that is what makes a resubmitted graph finish only what is missing.
            overwrite = False if args.stage else scene.sspc.overwrite
            run = addon.runner.FramesRun(scene, view_layer, frames, overwrite=overwrite,
                                         stage=args.stage)
        summary = run.run_to_end()
    except (addon.errors.SSPCError, addon.backend.ModuleMissing) as e:
        print("sspc: error: %s" % e, file=sys.stderr, flush=True)
        return 1
    except KeyboardInterrupt:
        print("sspc: interrupted; nothing written for the current frame", file=sys.stderr)
        return 130
    return 130 if summary.cancelled else 0


if __name__ == "__main__":
    _argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    try:
        _code = main(_argv)
    except SystemExit as _e:  # argparse: usage errors (2), --help (0)
        _code = _e.code if isinstance(_e.code, int) else (1 if _e.code else 0)
        if isinstance(_e.code, str):
            print(_e.code, file=sys.stderr)
    sys.exit(_code)  # Blender exits with this status
