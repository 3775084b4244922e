"""Frames of one input, decoded into the working space.

NaN/Inf policy (renderers leave fireflies): in W, NaN is 0 and +/-Inf is clamped to 1/0; in T0
and T1, non-finite values are written as 0 and counted per frame for the run's summary.
"""

from __future__ import annotations

import threading
from collections import Counter
from dataclasses import dataclass, replace

import numpy as np

from .colour.transfer import decode_lut
from .dtype import codes_to_float32, to_float32
from .errors import BaryCompError
from .images.read import RowReader, read_pixels
from .plan import InputPlan

_CODES = (np.uint8, np.uint16)  # integer code types: decoded through tables, always finite
_UNIT_RANGE: dict[int, tuple[np.ndarray, bool]] = {}


def _in_unit_range(table: np.ndarray) -> bool:
    """Whether a decoding table's values all lie in [0, 1] (tables are cached, so is this)."""
    known = _UNIT_RANGE.get(id(table))
    if known is None or known[0] is not table:
        known = _UNIT_RANGE[id(table)] = (table, bool(table.min() >= 0.0 and table.max() <= 1.0))
    return known[1]


@dataclass(frozen=True)
class Layer:
    """One input's frame: ``pixels`` is ``H x W x (C [+ 1])`` float32 (colour, then alpha),
    non-finite values replaced; ``colour`` and ``alpha`` are views into it."""

    pixels: np.ndarray
    channels: int
    nonfinite: int
    shared: bool = False  # kept for other frames (stills, held frames): never to be modified
    bounded: bool = False  # decoded from integer codes to values in [0, 1]: clamping is a no-op

    @property
    def colour(self) -> np.ndarray:
        return self.pixels[:, :, : self.channels]

    @property
    def alpha(self) -> np.ndarray | None:
        return self.pixels[:, :, self.channels :] if self.pixels.shape[2] > self.channels else None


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

    A layer marked ``shared`` must not be modified; others belong to the caller. W is loaded
    without its alpha (the weights are its colour channels), and so is every input with
    ``alpha=False`` (for outputs that do not store alpha).
    """

    def __init__(self, plan: InputPlan, width: int, height: int, *, alpha: bool = True):
        self.plan = plan
        self.width, self.height = width, height
        self._weights = plan.label == "W"
        self._alpha = alpha and plan.has_alpha and not self._weights
        self._lock = threading.Lock()
        self._cache: dict[int | None, Layer] = {}
        # Only frames used more than once (stills, held frames) are worth keeping.
        uses = Counter(plan.frame_map.values()) if not plan.source.is_still else Counter({0: 2})
        self._reused = {sf for sf, n in uses.items() if n > 1}

    def load(self, frame: int) -> Layer:
        source_frame = self.plan.source_frame(frame)
        layer = self._cache.get(source_frame)
        if layer is not None:
            return layer
        layer = self._decode(source_frame, frame)
        if source_frame in self._reused:
            layer = replace(layer, shared=True)
            with self._lock:
                self._cache = {source_frame: layer}
        return layer

    def _decode(self, source_frame: int | None, frame: int) -> Layer:
        channels = self.plan.colour_channels
        if source_frame is None:
            pixels = np.zeros((self.height, self.width, channels + self._alpha), np.float32)
            return Layer(pixels, channels, 0)
        props = self.plan.props[source_frame]
        selection = self.plan.selection[source_frame]
        if not self._alpha and selection.alpha is not None:
            selection = replace(selection, alpha=None)
        try:
            raw = read_pixels(props.path, selection, props.parts[selection.part])
        except BaryCompError as exc:
            exc.frame = frame
            raise
        pixels, bounded = self._to_working(raw, channels)
        # Integer codes decode to finite values: only float files need the NaN/Inf pass.
        nonfinite = 0 if raw.dtype in _CODES else _sanitise(pixels, weights=self._weights)
        return Layer(pixels, channels, nonfinite, bounded=bounded)

    def _to_working(self, raw: np.ndarray, channels: int) -> tuple[np.ndarray, bool]:
        """Pixels in the working space, and whether they are known to lie in [0, 1]."""
        conversion = self.plan.to_working
        has_alpha = raw.shape[2] > channels
        if raw.dtype in _CODES:
            bits = 8 if raw.dtype == np.uint8 else 16
            lut = conversion.decode_lut(bits)
            if lut is None:
                pixels = to_float32(raw)
                pixels[:, :, :channels] = conversion(np.ascontiguousarray(pixels[:, :, :channels]))
                return pixels, False
            # Colour through the decoding table, alpha through the plain normalisation.
            tables = [lut] * channels + [decode_lut(bits, srgb=False)] * has_alpha
            return codes_to_float32(raw, tables), all(_in_unit_range(t) for t in tables)
        if conversion.kernel is not None:
            raw[:, :, :channels] = conversion(np.ascontiguousarray(raw[:, :, :channels]))
        return raw, False


class Bands:
    """Rows of one input's frame in the working space, read band by band from the file (or cut
    from a whole-frame layer for stills, held and black frames)."""

    def __init__(self, loader: InputLoader, frame: int):
        self._loader, self._frame = loader, frame
        self.nonfinite = 0
        self._reader = None
        self._layer = None
        plan = loader.plan
        source_frame = plan.source_frame(frame)
        part = None
        if source_frame is not None and source_frame not in loader._reused:
            props = plan.props[source_frame]
            selection = plan.selection[source_frame]
            part = props.parts[selection.part]
        if part is None or part.data_window != part.display_window:
            self._layer = loader.load(frame)
            self.nonfinite = self._layer.nonfinite
            return
        if not loader._alpha and selection.alpha is not None:
            selection = replace(selection, alpha=None)
        try:
            self._reader = RowReader(props.path, selection, part)
        except BaryCompError as exc:
            exc.frame = frame
            raise

    def rows(self, y0: int, y1: int) -> Layer:
        channels = self._loader.plan.colour_channels
        if self._layer is not None:
            return Layer(self._layer.pixels[y0:y1], channels, 0, shared=True, bounded=self._layer.bounded)
        try:
            raw = self._reader.rows(y0, y1)
        except BaryCompError as exc:
            exc.frame = self._frame
            raise
        pixels, bounded = self._loader._to_working(raw, channels)
        if raw.dtype not in _CODES:
            self.nonfinite += _sanitise(pixels, weights=self._loader._weights)
        return Layer(pixels, channels, 0, bounded=bounded)

    def close(self) -> None:
        if self._reader is not None:
            self._reader.close()
