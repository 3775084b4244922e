"""Frames of one input, decoded into the working space.

NaN/Inf policy (renderers leave fireflies): in W, NaN is 0 and +/-Inf is clamped to 1/0; in T0
and T1, non-finite values are written as 0 and counted per frame for the run's summary.
"""

from __future__ import annotations

import os
import threading
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from bary_comp.colour.transfer import decode_lut
from bary_comp.errors import BaryCompError
from bary_comp.io.dtype import codes_to_float32, to_float32
from bary_comp.io.read import RowReader, read_pixels
from bary_comp.io.video_probe import VideoProps
from bary_comp.io.video_read import VideoDecoder
from bary_comp.pipeline.input_plan import InputPlan
from bary_comp.pipeline.inputs import Role
from bary_comp.pipeline.shared_reads import SharedReads, SharedRowReader, keeps_alpha, read_selection

_CODES = (np.uint8, np.uint16)  # integer code types: decoded through tables, always finite


@dataclass(frozen=True)
class DecodedFrame:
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

    A decoded frame marked ``shared`` must not be modified; others belong to the caller. W is loaded
    without its alpha (the weights are its colour channels), and so is every input with
    ``alpha=False`` (for outputs that do not store alpha). Loaders made together by
    :func:`input_loaders` decode a file several of them name once per frame (``shared_reads``).
    """

    def __init__(
        self, plan: InputPlan, width: int, height: int, *, alpha: bool = True, shared_reads: SharedReads | None = None
    ):
        self.plan = plan
        self.width, self.height = width, height
        self.shared_reads = shared_reads
        self._weights = plan.role is Role.weight
        self._alpha = keeps_alpha(plan, alpha)
        self._lock = threading.Lock()
        self._cache: dict[int | None, DecodedFrame] = {}
        # Only frames used more than once (stills, held frames) are worth keeping.
        uses = Counter(plan.frame_map.values()) if not plan.source.is_still else Counter({0: 2})
        self._reused = {sf for sf, n in uses.items() if n > 1}
        self._tables: dict[tuple[int, int], tuple[list | None, bool]] = {}  # by (bits, channel count)
        self._video = _video_decoder(plan) if plan.source.is_video else None

    def is_reused(self, source_frame: int | None) -> bool:
        """Whether the source frame serves several frames (a still, a held frame): decoded whole, once."""
        return source_frame in self._reused

    def load(self, frame: int) -> DecodedFrame:
        source_frame = self.plan.source_frame(frame)
        decoded = self._cache.get(source_frame)
        if decoded is not None:
            return decoded
        decoded = self._decode(source_frame, frame)
        if source_frame in self._reused:
            decoded = replace(decoded, shared=True)
            with self._lock:
                self._cache = {source_frame: decoded}
        return decoded

    def _decode(self, source_frame: int | None, frame: int) -> DecodedFrame:
        channels = self.plan.colour_channels
        if source_frame is None:
            pixels = np.zeros((self.height, self.width, channels + self._alpha), np.float32)
            return DecodedFrame(pixels, channels, 0)
        props = self.plan.props[source_frame]
        selection = self.selection(source_frame)
        try:
            if self._video is not None:
                return self.to_frame(self._video.read(source_frame, len(selection.indices)))
            raw = self.shared_reads.whole(self.plan.label, frame) if self.shared_reads is not None else None
            if raw is None:
                raw = read_pixels(props.path, selection, props.parts[selection.part])
        except BaryCompError as exc:
            exc.frame = frame
            raise
        return self.to_frame(raw)

    def selection(self, source_frame: int):
        """The channels to read of a source frame: its selection, without alpha unless kept."""
        return read_selection(self.plan, source_frame, self._alpha)

    def to_frame(self, raw: np.ndarray) -> DecodedFrame:
        """Pixels as read (a whole frame or a band) in the working space, NaN/Inf replaced.

        Integer codes decode to finite values, so only float files need the NaN/Inf pass."""
        channels = self.plan.colour_channels
        conversion = self.plan.to_working
        if raw.dtype in _CODES:
            tables, bounded = self._decode_tables(raw.dtype, raw.shape[2])
            if tables is not None:
                return DecodedFrame(codes_to_float32(raw, tables), channels, 0, bounded=bounded)
            pixels = to_float32(raw)
            pixels[:, :, :channels] = conversion(np.ascontiguousarray(pixels[:, :, :channels]))
            return DecodedFrame(pixels, channels, 0)
        if conversion.kernel is not None:
            raw[:, :, :channels] = conversion(np.ascontiguousarray(raw[:, :, :channels]))
        return DecodedFrame(raw, channels, _sanitise(raw, weights=self._weights))

    def _decode_tables(self, dtype, count: int) -> tuple[list | None, bool]:
        """Per-channel lookup tables from codes to the working space (colour through the
        conversion's table, alpha through the plain normalisation), or None when the conversion
        is no table; and whether every value they give lies in [0, 1]."""
        bits = 8 if dtype == np.uint8 else 16
        known = self._tables.get((bits, count))
        if known is None:
            channels = self.plan.colour_channels
            lut = self.plan.to_working.decode_lut(bits)
            if lut is None:
                known = (None, False)
            else:
                tables = [lut] * channels + [decode_lut(bits, srgb=False)] * (count - channels)
                known = (tables, all(bool(t.min() >= 0.0 and t.max() <= 1.0) for t in tables))
            self._tables[(bits, count)] = known
        return known


def _video_decoder(plan: InputPlan):
    """One decoder for a video input. Its cache holds the frames in flight on the worker threads
    (up to two per core) and a few more: a frame decoded on the way to another, or read again
    as a temporal filter's neighbour, is then not decoded twice."""
    props = next(iter(plan.props.values()), None)
    if props is None:
        return None  # every frame black
    assert isinstance(props, VideoProps), "a video input's headers"
    return VideoDecoder(props, cache_frames=2 * (os.cpu_count() or 1) + 4)


def input_loaders(plans: Mapping[str, InputPlan], width: int, height: int, *, alpha: bool) -> dict[str, InputLoader]:
    """A loader per input (by label) of one render; a file several of them name (the lights of
    one multilayer W) is decoded once per frame for all of them (``pipeline.shared_reads``)."""
    shared = SharedReads(plans, alpha=alpha)
    return {label: InputLoader(p, width, height, alpha=alpha, shared_reads=shared) for label, p in plans.items()}


class Bands:
    """Rows of one input's frame in the working space, read band by band from the file, tiled
    or not, whatever its data window (or cut from a whole decoded frame for stills, held and black
    frames). ``reader``: the input's rows through a reader its file's group shares
    (``pipeline.shared_reads.RowShares``), instead of one of its own."""

    def __init__(self, loader: InputLoader, frame: int, reader: SharedRowReader | None = None):
        self._loader, self._frame = loader, frame
        self.nonfinite = 0
        self._reader: RowReader | SharedRowReader | None = None
        self._whole: DecodedFrame | None = None
        plan = loader.plan
        source_frame = plan.source_frame(frame)
        part = None
        if source_frame is not None and not loader.is_reused(source_frame) and not plan.source.is_video:
            props = plan.props[source_frame]
            selection = plan.selection[source_frame]
            part = props.parts[selection.part]
        if part is None or source_frame is None:
            self._whole = loader.load(frame)
            self.nonfinite = self._whole.nonfinite
            return
        selection = loader.selection(source_frame)
        try:
            self._reader = reader if reader is not None else RowReader(props.path, selection, part)
        except BaryCompError as exc:
            exc.frame = frame
            raise

    def rows(self, y0: int, y1: int) -> DecodedFrame:
        channels = self._loader.plan.colour_channels
        if self._whole is not None:
            return DecodedFrame(self._whole.pixels[y0:y1], channels, 0, shared=True, bounded=self._whole.bounded)
        assert self._reader is not None, "a frame not decoded whole is read by rows"
        try:
            raw = self._reader.rows(y0, y1)
        except BaryCompError as exc:
            exc.frame = self._frame
            raise
        decoded = self._loader.to_frame(raw)
        self.nonfinite += decoded.nonfinite
        return decoded

    def close(self) -> None:
        if self._reader is not None:
            self._reader.close()
