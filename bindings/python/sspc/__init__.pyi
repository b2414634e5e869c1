# SPDX-License-Identifier: GPL-3.0-or-later
import os
from typing import Any, Callable, Literal, Optional, Union

import numpy as np
import numpy.typing as npt

from . import metrics as metrics

__version__: str

Setting = Literal["A", "B", "C", "D", "a", "b", "c", "d"]
PathLike = Union[str, os.PathLike[str]]
ProgressCallback = Callable[[float, str], Optional[bool]]
"""progress(fraction in [0, 1], stage) -> False to cancel (None or True: go on)."""

class Cancelled(Exception):
    """Raised when the progress callback returned False; nothing was returned or written."""

class Options:
    """Every knob of the post-correction; the defaults are the paper's ("paper" preset)."""

    # <generated option attributes>
    setting: Setting
    """Combination function A..D (D: the paper's Eq. 2 with cross-bilateral weights; A: Eq.
    1 without weights; B: Eq. 1 with weights; C: Eq. 2 without weights)."""
    window: int
    """Combination window side in pixels, odd."""
    epochs: int
    """Passes over the shuffled patch list."""
    patch_size: int
    """Training patch side in pixels."""
    patch_stride: int
    """Spacing of the training patch grid in pixels."""
    batch_size: int
    """Patches per Adam step."""
    hidden_layers: int
    """3x3 conv + ReLU layers before the output conv."""
    hidden_width: int
    """Filters per hidden layer (multiples of 8 are fastest; 16: the paper)."""
    warmup_step: bool
    """The official script's extra first Adam step on random patches."""
    warmup_patches: int
    """Patches of the warm-up step (at most batch_size)."""
    learning_rate_scale: float
    """Lr = scale * sqrt(mean((yA - yB)^2 / 4))."""
    seed: int
    """Seed of the network initialisation and the patch shuffling."""
    threads: int
    """Worker threads (0: all cores)."""
    deterministic: bool
    """The same bits whatever the thread count (weight gradients image by image, summed in a
    fixed order; slower only where the threads do not divide a network pass's images)."""
    use_albedo: bool
    """Use the albedo buffers (Denoising Albedo)."""
    use_normal: bool
    """Use the normal buffers (Denoising Normal)."""
    use_visibility: bool
    """Use the visibility buffers when given (e.g. AO)."""
    use_depth: bool
    """Use the depth buffers (Denoising Depth) as a network input."""
    held_out: bool
    """Train two networks on a checkerboard of patch-size tiles, each correcting the tiles
    it never saw (unbiased error estimates)."""
    early_stopping_patience: int
    """With held_out: stop after this many epochs without a lower held-out estimate (0:
    never)."""
    safety_net: bool
    """Blend each tile back towards the denoised image where that lowers the estimated
    error, and the whole frame where the correction is not estimated clearly better."""
    safety_tile: int
    """Tile side of the safety net."""
    auto_select: bool
    """Choose window, network size and features per frame by the held-out estimate."""
    refit: bool
    """With auto_select: train the chosen model again on every tile and output that."""
    time_budget: float
    """Seconds auto_select may spend (0: no limit)."""
    allow_dependent_halves: bool
    """Correct even when the two halves are the same image (for experiments: the result and
    the estimates are then meaningless)."""
    warm_start_epochs: int
    """Epochs of a frame that starts from the previous frame's network (animation)."""
    temporal_history: bool
    """In a warm-started frame, blend each tile towards the previous frame's output moved
    along the motion pass where that lowers the estimated error (needs motion, depth)."""
    memory_budget: int
    """MiB the correction may allocate beyond its inputs; the network infers large frames in
    slabs of rows sized to what the frame's own buffers leave of it (0: the whole frame at
    once)."""
    # </generated>
    @property
    def preset(self) -> str:
        """The preset these options started from."""
    def __init__(
        self,
        preset: str = "paper",
        *,
        # <generated option keywords>
        setting: Setting = ...,
        window: int = ...,
        epochs: int = ...,
        patch_size: int = ...,
        patch_stride: int = ...,
        batch_size: int = ...,
        hidden_layers: int = ...,
        hidden_width: int = ...,
        warmup_step: bool = ...,
        warmup_patches: int = ...,
        learning_rate_scale: float = ...,
        seed: int = ...,
        threads: int = ...,
        deterministic: bool = ...,
        use_albedo: bool = ...,
        use_normal: bool = ...,
        use_visibility: bool = ...,
        use_depth: bool = ...,
        held_out: bool = ...,
        early_stopping_patience: int = ...,
        safety_net: bool = ...,
        safety_tile: int = ...,
        auto_select: bool = ...,
        refit: bool = ...,
        time_budget: float = ...,
        allow_dependent_halves: bool = ...,
        warm_start_epochs: int = ...,
        temporal_history: bool = ...,
        memory_budget: int = ...,
        # </generated>
    ) -> None:
        """Options of `preset` with overrides (TypeError: bad name or type; ValueError: bad value)."""
    def validate(self) -> None:
        """Raises ValueError naming the first bad option."""
    def to_dict(self) -> dict[str, Any]:
        """{"preset": ..., "setting": ..., ...}; Options(**d) rebuilds them."""
    def copy(self) -> Options: ...
    def __copy__(self) -> Options: ...
    def __deepcopy__(self, memo: Any) -> Options: ...
    def __eq__(self, other: object) -> bool: ...

def presets() -> dict[str, str]:
    """The presets, fastest first: {name: what it trades}."""

def preset(name: str) -> Options:
    """The Options of preset `name` (ValueError for an unknown name)."""

def option_table() -> list[dict[str, Any]]:
    """Every option: {"name", "type", "min", "max", "doc"}, in the order of Options."""

def request_fields() -> list[dict[str, Any]]:
    """correct_files()' keywords besides options and files: {"name", "type", "section", "doc"}."""

class ModelState:
    """The network one frame's correction trained, with its model: report["model_state"] of
    correct(), the next frame's correct(..., warm_start=state)."""

    setting: str
    window: int
    hidden_layers: int
    hidden_width: int
    features: list[str]
    frames: int
    """Frames the network was trained on (1: trained from scratch)."""
    adam_steps: int
    parameter_count: int
    def describe(self) -> str: ...
    def to_bytes(self) -> bytes:
        """The state in sspc's versioned binary format (with a checksum)."""
    @staticmethod
    def from_bytes(data: bytes) -> "ModelState":
        """Reads to_bytes()' output; ValueError saying what is wrong otherwise."""

def buffer_kinds() -> list[dict[str, Any]]:
    """The kinds of image of one half: {"name", "required", "channels"}."""

def correct(
    # <generated correct images>
    noisy_a: npt.ArrayLike,
    noisy_b: npt.ArrayLike,
    denoised_a: npt.ArrayLike,
    denoised_b: npt.ArrayLike,
    *,
    albedo_a: Optional[npt.ArrayLike] = None,
    albedo_b: Optional[npt.ArrayLike] = None,
    normal_a: Optional[npt.ArrayLike] = None,
    normal_b: Optional[npt.ArrayLike] = None,
    visibility_a: Optional[npt.ArrayLike] = None,
    visibility_b: Optional[npt.ArrayLike] = None,
    depth_a: Optional[npt.ArrayLike] = None,
    depth_b: Optional[npt.ArrayLike] = None,
    # </generated>
    preset: str = "paper",
    options: Optional[Options] = None,
    progress: Optional[ProgressCallback] = None,
    # <generated correct options>
    setting: Setting = ...,
    window: int = ...,
    epochs: int = ...,
    patch_size: int = ...,
    patch_stride: int = ...,
    batch_size: int = ...,
    hidden_layers: int = ...,
    hidden_width: int = ...,
    warmup_step: bool = ...,
    warmup_patches: int = ...,
    learning_rate_scale: float = ...,
    seed: int = ...,
    threads: int = ...,
    deterministic: bool = ...,
    use_albedo: bool = ...,
    use_normal: bool = ...,
    use_visibility: bool = ...,
    use_depth: bool = ...,
    held_out: bool = ...,
    early_stopping_patience: int = ...,
    safety_net: bool = ...,
    safety_tile: int = ...,
    auto_select: bool = ...,
    refit: bool = ...,
    time_budget: float = ...,
    allow_dependent_halves: bool = ...,
    warm_start_epochs: int = ...,
    temporal_history: bool = ...,
    memory_budget: int = ...,
    # </generated>
    halves: bool = False,
    warm_start: Optional[ModelState] = None,
    motion: Optional[npt.ArrayLike] = None,
) -> Any:
    """Post-corrects one frame from its two halves; returns (H x W x 3 float32, report), and
    with halves=True also the corrected halves (g_A, g_B).

    Colour, albedo and normal arrays are H x W x 3 or 4; visibility and depth H x W or
    H x W x C. float32 is read in place (any strides); float16/float64 are converted. The GIL
    is released; progress(fraction, stage) returning False raises Cancelled.
    report["model_state"] is the trained network; warm_start= starts from one (animation),
    and with motion= (the Vector pass, H x W x C, C >= 2) and depth its output too.
    """

def correct_files(
    seed_a: Optional[PathLike],
    seed_b: Optional[PathLike],
    output: PathLike,
    *,
    preset: str = "paper",
    options: Optional[Options] = None,
    progress: Optional[ProgressCallback] = None,
    # <generated correct_files options>
    setting: Setting = ...,
    window: int = ...,
    epochs: int = ...,
    patch_size: int = ...,
    patch_stride: int = ...,
    batch_size: int = ...,
    hidden_layers: int = ...,
    hidden_width: int = ...,
    warmup_step: bool = ...,
    warmup_patches: int = ...,
    learning_rate_scale: float = ...,
    seed: int = ...,
    threads: int = ...,
    deterministic: bool = ...,
    use_albedo: bool = ...,
    use_normal: bool = ...,
    use_visibility: bool = ...,
    use_depth: bool = ...,
    held_out: bool = ...,
    early_stopping_patience: int = ...,
    safety_net: bool = ...,
    safety_tile: int = ...,
    auto_select: bool = ...,
    refit: bool = ...,
    time_budget: float = ...,
    allow_dependent_halves: bool = ...,
    warm_start_epochs: int = ...,
    temporal_history: bool = ...,
    memory_budget: int = ...,
    verbose: bool = False,
    quiet: bool = False,
    max_pixels: int = ...,
    view_layer: Optional[str] = None,
    noisy_pass: Optional[str] = None,
    denoised_pass: Optional[str] = None,
    visibility_pass: Optional[str] = None,
    replace_combined: bool = False,
    overwrite_input: bool = False,
    reference: Optional[PathLike] = None,
    report: Optional[PathLike] = None,
    colorspace: Optional[str] = None,
    preview: Optional[PathLike] = None,
    preview_display: Optional[str] = None,
    preview_view: Optional[str] = None,
    frames: Optional[str] = None,
    warm_start: Optional[PathLike] = None,
    save_state: Optional[PathLike] = None,
    noisy_a: Optional[PathLike] = None,
    noisy_b: Optional[PathLike] = None,
    denoised_a: Optional[PathLike] = None,
    denoised_b: Optional[PathLike] = None,
    albedo_a: Optional[PathLike] = None,
    albedo_b: Optional[PathLike] = None,
    normal_a: Optional[PathLike] = None,
    normal_b: Optional[PathLike] = None,
    visibility_a: Optional[PathLike] = None,
    visibility_b: Optional[PathLike] = None,
    depth_a: Optional[PathLike] = None,
    depth_b: Optional[PathLike] = None,
    # </generated>
) -> dict[str, Any]:
    """The `sspc` command's file route in-process (same passes, atomic write, same output).

    Returns the --report document as a dict plus "notes". OSError for file problems,
    ValueError for bad options, Cancelled when progress returned False.
    """

__all__ = [
    "Cancelled",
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
