"""Frames of one input, decoded into the working space.

NaN/Inf policy (renderers leave fireflies): in W, NaN is 0 and +/-Inf is clamped to 1/0; in T0
and T1, non-finite values are written as 0 and counted per frame for the run's summary.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from .dtype import codes_to_float32, to_float32
from .errors import BaryCompError
from .images.read import read_pixels
from .plan import InputPlan


@dataclass(frozen=True)
class Layer:
    """One input's frame: colour (``H x W x 1|3``), optional alpha, non-finite values replaced."""

    colour: np.ndarray
    alpha: np.ndarray | None
    nonfinite: int


def _sanitise(colour: np.ndarray, *, weights: bool) -> int:
    # A full-frame sum is one cheap pass; only frames that hold NaN/Inf pay for the mask.
    with np.errstate(over="ignore", invalid="ignore"):
        total = np.add.reduce(colour, axis=None)
    if np.isfinite(total):
        return 0
    bad = ~np.isfinite(colour)
    count = int(np.count_nonzero(bad))
    if count == 0:
        return 0  # the sum overflowed on large finite values
    if weights:
        np.nan_to_num(colour, copy=False, nan=0.0, posinf=1.0, neginf=0.0)
    else:
        colour[bad] = 0.0
    return count


class InputLoader:
    """Loads frames of one input; stills and held frames are decoded once and shared.

    Arrays handed out are shared and must not be modified by callers.
    """

    def __init__(self, plan: InputPlan, width: int, height: int):
        self.plan = plan
        self.width, self.height = width, height
        self._weights = plan.label == "W"
        self._lock = threading.Lock()
        self._cache: tuple[int | None, Layer] | None = None

    def load(self, frame: int) -> Layer:
        source_frame = self.plan.source_frame(frame)
        cached = self._cache
        if cached is not None and cached[0] == source_frame:
            return cached[1]
        layer = self._decode(source_frame, frame)
        with self._lock:
            self._cache = (source_frame, layer)
        return layer

    def _decode(self, source_frame: int | None, frame: int) -> Layer:
        channels = self.plan.colour_channels
        if source_frame is None:
            colour = np.zeros((self.height, self.width, channels), np.float32)
            alpha = np.zeros((self.height, self.width, 1), np.float32) if self.plan.has_alpha else None
            return Layer(colour, alpha, 0)
        props = self.plan.props[source_frame]
        selection = self.plan.selection[source_frame]
        part = props.parts[selection.part]
        try:
            pixels = read_pixels(props.path, selection, part)
        except BaryCompError as exc:
            exc.frame = frame
            raise
        colour_raw = pixels[:, :, :channels]
        alpha = None
        if selection.alpha is not None:
            alpha = to_float32(np.ascontiguousarray(pixels[:, :, channels:]))
        conversion = self.plan.to_working
        if pixels.dtype in (np.uint8, np.uint16):
            lut = conversion.decode_lut(8 if pixels.dtype == np.uint8 else 16)
            if lut is not None:
                colour = codes_to_float32(colour_raw, lut)
            else:
                colour = conversion(to_float32(colour_raw))
        else:
            colour = conversion(np.ascontiguousarray(colour_raw))
        nonfinite = _sanitise(colour, weights=self._weights)
        if alpha is not None:
            nonfinite += _sanitise(alpha, weights=self._weights)
        return Layer(colour, alpha, nonfinite)
