"""The Blender side of a post-corrected render (main thread only, no UI).

One frame: pick the denoiser route, compute the output path, render the two seed halves into
a private folder beside the output (every scene setting that is changed is restored
afterwards), run the correction (jobs.py), then load the result and clean up.
"""

import os
import re
import shutil
import tempfile

import bpy

RESULT_IMAGE = "SSPC Result"
RESULT_NODE = "SSPC Result"
VIEWER_NODE = "SSPC Viewer"


class SSPCError(RuntimeError):
    """A problem the user has to fix (shown as the operator's error)."""


# ---------------------------------------------------------------------------------------------
# setting and restoring scene settings


class SceneSettings:
    """Changes attributes for the duration of a with-block and restores every one.

    Restoring runs in reverse order, then once more in the order of the first change for
    settings that came back wrong (a colour depth re-clamped by the restored file format).
    The frame is restored with frame_set().
    """

    def __init__(self, scene=None):
        self.scene = scene
        self._saved = []
        self._frame = None

    def set(self, owner, attr, value):
        old = getattr(owner, attr)
        self._saved.append((owner, attr, old))
        if old != value:
            setattr(owner, attr, value)

    # Changing the file format re-clamps these; saved first so that they come back too.
    FORMAT_DEPENDENT = ("color_depth", "color_mode", "exr_codec", "quality", "compression",
                        "use_preview")

    def set_format(self, image_settings, file_format):
        for attr in self.FORMAT_DEPENDENT:
            if hasattr(image_settings, attr):
                self.set(image_settings, attr, getattr(image_settings, attr))
        self.set(image_settings, "file_format", file_format)

    def set_frame(self, frame):
        if self._frame is None:
            self._frame = (self.scene.frame_current, self.scene.frame_subframe)
        self.scene.frame_set(frame)

    def restore(self):
        originals = {}
        for owner, attr, old in self._saved:
            originals.setdefault((owner.as_pointer(), attr), (owner, attr, old))
        # The file format first, then what depends on it, then the rest.
        order = sorted(originals.values(), key=lambda e: e[1] != "file_format")
        for owner, attr, old in reversed(self._saved):
            try:
                if getattr(owner, attr) != old:
                    setattr(owner, attr, old)
            except (TypeError, AttributeError, ValueError):
                pass  # fixed below
        # Settings that depend on each other (restoring the file format re-clamps the
        # colour depth) are set once more in the order they were first changed.
        for owner, attr, old in order:
            if getattr(owner, attr) != old:
                setattr(owner, attr, old)  # an error here is a real one
        self._saved.clear()
        if self._frame is not None:
            frame, subframe = self._frame
            self._frame = None
            self.scene.frame_set(frame, subframe=subframe)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.restore()
        return False


# ---------------------------------------------------------------------------------------------
# which denoiser


def compositor_tree(scene):
    """The scene's compositing node tree, or None when the compositor is not in use."""
    if bpy.app.version >= (5, 0, 0):  # 5.0 replaced scene.node_tree with a node group
        return getattr(scene, "compositing_node_group", None)
    return scene.node_tree if scene.use_nodes else None


_denoisers = None


def cycles_denoisers():
    """The Cycles denoisers this Blender build can run ('OPENIMAGEDENOISE', 'OPTIX');
    looked up once per session (the panel asks on every redraw)."""
    global _denoisers
    if _denoisers is None:
        _denoisers = _find_cycles_denoisers()
    return list(_denoisers)


def _find_cycles_denoisers():
    names = []
    try:
        import _cycles
        if getattr(_cycles, "with_openimagedenoise", False):
            names.append("OPENIMAGEDENOISE")
    except ImportError:
        pass
    try:
        prefs = bpy.context.preferences.addons["cycles"].preferences
        if prefs.get_devices_for_type("OPTIX"):
            names.append("OPTIX")
    except Exception:  # no Cycles preferences, no CUDA runtime, ...
        pass
    return names


_PASSTHROUGH = {"NodeReroute", "CompositorNodeRLayers"}


def compositor_filter(scene):
    """Names of the compositor nodes that change what reaches the Composite output.

    Empty when the compositor is off, has no linked Composite node, or only passes the
    render through (reroutes, muted nodes, and Denoise nodes when the build has no
    OpenImageDenoise: they copy their input).
    """
    if not scene.render.use_compositing:
        return []
    tree = compositor_tree(scene)
    if tree is None:
        return []
    oidn = "OPENIMAGEDENOISE" in cycles_denoisers()
    outputs = [n for n in tree.nodes
               if n.bl_idname == "CompositorNodeComposite" and not n.mute
               and n.inputs and n.inputs[0].is_linked]
    active = [n for n in outputs if getattr(n, "is_active_output", False)]
    effective, seen = [], set()

    def visit(node):
        if node.name in seen:
            return
        seen.add(node.name)
        passthrough = (node.mute or node.bl_idname in _PASSTHROUGH
                       or (node.bl_idname == "CompositorNodeDenoise" and not oidn))
        if not passthrough:
            effective.append(node.name)
        for socket in node.inputs:
            for link in socket.links:
                if not getattr(link, "is_muted", False) and link.is_valid:
                    visit(link.from_node)

    for out in (active or outputs)[:1]:
        for link in out.inputs[0].links:
            visit(link.from_node)
    return effective


class Route:
    """Where the denoised image comes from."""

    def __init__(self, kind, text, disable_cycles_denoising=False):
        self.kind = kind  # "CYCLES" or "COMPOSITOR"
        self.text = text
        self.disable_cycles_denoising = disable_cycles_denoising


def choose_route(scene, view_layer):
    if scene.render.engine != "CYCLES":
        raise SSPCError("Post-correction needs Cycles (two seeds with Denoising Data); the "
                        "render engine is %s" % scene.render.engine)
    cycles = scene.cycles
    wants = bool(cycles.use_denoising and view_layer.cycles.use_denoising)
    available = cycles_denoisers()
    if wants and available and cycles.denoiser in available:
        return Route("CYCLES", "Cycles denoiser (%s): Noisy Image + Combined"
                     % cycles.denoiser)
    nodes = compositor_filter(scene)
    if nodes:
        text = "compositor (%s): Composite.Combined" % ", ".join(nodes[:3])
        if wants:
            text += "; Cycles denoising is off for the seed renders (%s)" % (
                "this build has no Cycles denoiser" if not available
                else "denoiser %s unavailable" % cycles.denoiser)
        return Route("COMPOSITOR", text, disable_cycles_denoising=wants)
    if wants:
        why = ("this Blender build has no Cycles denoiser (no OpenImageDenoise, no OptiX)"
               if not available else "the denoiser %s is not available" % cycles.denoiser)
    else:
        why = "Cycles denoising is off for this scene/view layer"
    raise SSPCError(
        "No denoiser: %s, and the compositor does not filter the render (%s). Turn on "
        "Render > Sampling > Denoise with a build that has OpenImageDenoise, or put a "
        "filter (a Denoise node needs OpenImageDenoise too; e.g. Bilateral Blur) between "
        "Render Layers and Composite with Use Nodes and Post Processing > Compositing on."
        % (why, "compositing is off" if not scene.render.use_compositing
               else "no compositor nodes" if compositor_tree(scene) is None
               else "Composite only receives the render"))


# ---------------------------------------------------------------------------------------------
# paths


def output_path(scene, settings, frame):
    """The corrected EXR of `frame`: the scene's output path (or the panel's), numbered and
    suffixed the way Blender numbers its own multilayer EXR output. Reads no more than the
    path (the panel calls it while drawing, when nothing may be written)."""
    pattern = settings.output_path.strip() or scene.render.filepath
    if not pattern:
        raise SSPCError("No output path: set Output Properties > Output or the panel's "
                        "Output Path")
    return os.path.abspath(frame_path(pattern, frame))


_HASHES = re.compile(r"#+")


def frame_path(pattern, frame):
    """Blender's rule (RenderSettings.frame_path with a multilayer EXR format): '//' is the
    .blend's folder, the last run of '#' in the file name becomes the zero-padded frame
    (else 4 digits are appended), and '.exr' is added unless the name ends with it."""
    path = bpy.path.abspath(pattern)
    head, tail = os.path.split(path)
    runs = list(_HASHES.finditer(tail))
    if runs:
        run = runs[-1]
        number = "%0*d" % (run.end() - run.start(), frame)
        tail = tail[:run.start()] + number + tail[run.end():]
    else:
        tail += "%04d" % frame
    if not tail.lower().endswith(".exr"):
        tail += ".exr"
    return os.path.join(head, tail)


def seed_keep_paths(output):
    stem = output[:-4] if output.lower().endswith(".exr") else output
    return stem + ".seed_A.exr", stem + ".seed_B.exr"


class FramePlan:
    """Everything one frame needs; workdir holds the seed renders until cleanup()."""

    def __init__(self, frame, output, route, view_layer):
        self.frame = frame
        self.output = output
        self.route = route
        self.view_layer = view_layer
        out_dir = os.path.dirname(output)
        try:
            os.makedirs(out_dir, exist_ok=True)
            self.workdir = tempfile.mkdtemp(prefix=".sspc-%d-" % frame, dir=out_dir)
        except OSError as e:
            raise SSPCError("Cannot write into the output folder %s: %s" % (out_dir, e))
        self.seed_a = os.path.join(self.workdir, "seed_A.exr")
        self.seed_b = os.path.join(self.workdir, "seed_B.exr")

    def keep_seeds(self):
        a, b = seed_keep_paths(self.output)
        os.replace(self.seed_a, a)
        os.replace(self.seed_b, b)
        return a, b

    def cleanup(self):
        if self.workdir and os.path.isdir(self.workdir):
            shutil.rmtree(self.workdir, ignore_errors=True)
        self.workdir = None


# ---------------------------------------------------------------------------------------------
# rendering the two halves


def half_samples(scene):
    return max(1, scene.cycles.samples // 2)


def render_still(scene):
    """One render of the scene written to scene.render.filepath (replaceable in tests)."""
    return bpy.ops.render.render(write_still=True, scene=scene.name)


def render_seeds(scene, view_layer, settings, plan, log=None):
    """Renders plan.frame twice (seeds s and s+1, half the samples each) into plan's seed
    files. Every changed setting is restored before this returns or raises."""
    render, cycles = scene.render, scene.cycles
    base_seed = cycles.seed
    with SceneSettings(scene) as s:
        s.set_frame(plan.frame)
        s.set(cycles, "samples", half_samples(scene))
        s.set(render, "use_file_extension", True)
        im = render.image_settings
        s.set_format(im, "OPEN_EXR_MULTILAYER")
        s.set(im, "color_depth", "32")
        s.set(im, "exr_codec", "ZIP")
        s.set(im, "color_mode", "RGBA")
        s.set(view_layer.cycles, "denoising_store_passes", True)
        if settings.visibility_pass == "AO":
            s.set(view_layer, "use_pass_ambient_occlusion", True)
        if plan.route.disable_cycles_denoising:
            s.set(cycles, "use_denoising", False)
        for path, seed in ((plan.seed_a, base_seed), (plan.seed_b, base_seed + 1)):
            s.set(cycles, "seed", seed)
            s.set(render, "filepath", path)
            if log:
                log("frame %d: rendering seed %d (%d samples) ..."
                    % (plan.frame, seed, cycles.samples))
            result = render_still(scene)
            if "FINISHED" not in result:
                raise SSPCError("Render of frame %d cancelled" % plan.frame)
            if not os.path.isfile(path):
                raise SSPCError("Render of frame %d wrote no %s" % (plan.frame, path))


# ---------------------------------------------------------------------------------------------
# options for the module


def correction_options(settings, view_layer_name=None):
    """Keyword arguments of sspc.correct_files() from the panel's settings."""
    kw = {"preset": settings.preset.lower(), "threads": int(settings.threads)}
    if settings.use_custom:
        kw.update(epochs=int(settings.epochs), window=int(settings.window),
                  setting=settings.setting)
    if settings.preset == "AUTO" and settings.time_budget > 0:
        kw["time_budget"] = float(settings.time_budget)
    if settings.training_seed:
        kw["seed"] = int(settings.training_seed)
    if view_layer_name:
        kw["view_layer"] = view_layer_name
    if settings.visibility_pass == "AO":
        kw["visibility_pass"] = "AO"
    if settings.use_depth:
        kw["use_depth"] = True
    if settings.output_mode == "REPLACE_COMBINED":
        kw["replace_combined"] = True
    return kw


def cli_arguments(options):
    """The `sspc` command's arguments for the same options (for logs and tests)."""
    args = []
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is True:
            args.append(flag)
        elif value is not False and value is not None:
            args += [flag, str(value)]
    return args


# ---------------------------------------------------------------------------------------------
# after the correction


def load_result(scene, settings, output, view_layer_name):
    """Loads `output` as the Image datablock 'SSPC Result' (and wires the compositor node)."""
    if not (settings.load_image or settings.add_compositor_node):
        return None
    image = bpy.data.images.get(RESULT_IMAGE)
    if image is None:
        image = bpy.data.images.load(output, check_existing=False)
        image.name = RESULT_IMAGE
    else:
        image.filepath = output
        image.reload()
    if settings.add_compositor_node:
        wire_compositor(scene, image, view_layer_name)
    return image


def wire_compositor(scene, image, view_layer_name):
    """An Image node 'SSPC Result' showing the corrected EXR; when the add-on creates it, a
    Viewer node on its SSPC output. The Composite output is left alone."""
    tree = compositor_tree(scene)
    if tree is None:
        return None
    node = tree.nodes.get(RESULT_NODE)
    created = node is None
    if created:
        node = tree.nodes.new("CompositorNodeImage")
        node.name = node.label = RESULT_NODE
        comp = next((n for n in tree.nodes if n.bl_idname == "CompositorNodeComposite"), None)
        if comp is not None:
            node.location = (comp.location.x - 300, comp.location.y - 300)
    node.image = image
    try:
        node.layer = view_layer_name
    except (TypeError, ValueError):
        pass
    socket = node.outputs.get("SSPC")
    if created and socket is not None:
        viewer = tree.nodes.new("CompositorNodeViewer")
        viewer.name = viewer.label = VIEWER_NODE
        viewer.location = (node.location.x + 300, node.location.y)
        tree.links.new(socket, viewer.inputs[0])
    return node


# ---------------------------------------------------------------------------------------------
# frames


def frame_list(scene, frame_start=None, frame_end=None):
    start = scene.frame_start if frame_start is None or frame_start < 0 else frame_start
    end = scene.frame_end if frame_end is None or frame_end < 0 else frame_end
    if end < start:
        raise SSPCError("Empty frame range %d-%d" % (start, end))
    return list(range(start, end + 1, max(1, scene.frame_step)))


class Summary:
    """What a run did (pipeline.last_summary keeps the latest, for scripts and tests)."""

    def __init__(self):
        self.written = []  # (frame, path)
        self.skipped = []  # (frame, path) that existed already
        self.cancelled = False
        self.route = None
        self.last_report = None  # report dict of the last sspc.correct_files()

    def text(self):
        frames = [f for f, _ in self.written if f is not None]
        if self.written and len(frames) < len(self.written):  # files corrected
            parts = ["wrote %s" % self.written[-1][1]]
        else:
            parts = ["%d frame%s corrected" % (len(frames), "" if len(frames) == 1 else "s")]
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
        return ("estimated relMSE per half, no reference: denoised %.4g, output %.4g%s"
                % (e["denoised"], e["output"], "" if e["held_out"] else " (in-sample)"))


last_summary = None
