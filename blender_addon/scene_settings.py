# SPDX-License-Identifier: GPL-3.0-or-later
"""Changing scene settings for the length of a render and putting every one of them back:
the seed renders need settings the user did not choose (half the samples, two seeds, a 32-bit
multilayer EXR, Denoising Data passes, another frame), and the scene must look untouched
afterwards, also when a render fails or is cancelled, so SceneSettings records each change
and restores it on leaving its with-block. Main thread only (it changes bpy data).
"""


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
        if file_format == "OPEN_EXR_MULTILAYER" and hasattr(image_settings, "media_type"):
            # Blender 5.0: multilayer is a media type, which offers that file format; setting
            # it changes the format, so the format is saved first.
            self.set(image_settings, "file_format", image_settings.file_format)
            self.set(image_settings, "media_type", "MULTI_LAYER_IMAGE")
        self.set(image_settings, "file_format", file_format)

    def set_frame(self, frame):
        if self._frame is None:
            self._frame = (self.scene.frame_current, self.scene.frame_subframe)
        self.scene.frame_set(frame)

    def restore(self):
        originals = {}
        for owner, attr, old in self._saved:
            originals.setdefault((owner.as_pointer(), attr), (owner, attr, old))
        # The media type (5.0), the file format, then what depends on them.
        first = {"media_type": 0, "file_format": 1}
        order = sorted(originals.values(), key=lambda e: first.get(e[1], 2))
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
