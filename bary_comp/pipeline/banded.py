"""Frames in bands of rows, W filters included, so that memory does not grow with the picture.

When the W chain's footprint is finite (every filter but the whole-frame ones, see
docs/filters-in-bands.md), a frame goes through in bands of rows: for each band of output rows
``[y0, y1)`` the W stage reads the rows ``[a, b)`` of W, and of the guides a filter asks for,
with the chain's halo (``filters.bands.band_spans``), runs the chain on them under the band's
FrameContext and keeps the band's own rows; T0 and T1 are read for the band's own rows, blended
and handed to the frame's sink in strips of a fixed pixel budget. Every row of every input is read from its file once (a window
per input keeps the halo rows between bands).

Temporal filters need the same band of their neighbouring frames. The frames of a run are
rendered in groups, band by band across the group: for band ``j`` the W stage of every frame of
the group computes the band of each neighbour once (shared by the group's frames), and forgets
it when the group moves to band ``j + 1``. What is held is a window of bands, not of frames; a
neighbour outside the group is computed again by the next group (its band reads are deterministic,
so the result does not depend on how frames are grouped: farm chunks, Dask and ``--resume``
give the same bytes).

A weight whose chain needs the whole frame (optical flow, the bilateral blur, error diffusion,
regions, denoise) is filtered whole once per frame, by the renderer's whole-frame W stage, and
cut into the bands; T0, T1, the other weights and the blend still go band by band, so only that
weight is held whole. ``BARY_COMP_WHOLE_FRAMES`` makes every input whole instead.

Non-finite W: the inputs are sanitised when read (NaN/Inf never reach the chain), so the
band form holds for ``finite_only`` filters too.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import SupportsInt, cast

import numpy as np

from bary_comp.errors import BaryCompError
from bary_comp.filters.bands import band_spans
from bary_comp.filters.base import Footprint, FrameContext
from bary_comp.filters.chain import Chain
from bary_comp.pipeline.input_plan import InputPlan
from bary_comp.pipeline.inputs import Inputs
from bary_comp.pipeline.load import Bands, DecodedFrame, InputLoader
from bary_comp.pipeline.shared_reads import RowShares, SharedRowReader
from bary_comp.pipeline.sinks import FrameSink
from bary_comp.pipeline.wstage import LazyImages, WStage, guide_images

#: Set (to anything but "" or "0") to render every frame whole: the reference the banded
#: path is measured and tested against.
WHOLE_FRAMES_ENV = "BARY_COMP_WHOLE_FRAMES"

# Rows per band when frames stream through in bands. A band's float32 planes stay near the cache
# (1080p RGB: 2.9 MB a plane); 256-row bands measured up to 10% more CPU per frame and more
# system time, 64 or fewer no better. Wider frames get fewer rows, down to MIN_BAND_ROWS, so
# that a band holds about as many pixels as 128 rows of 1080p and memory does not grow with
# the picture.
BAND_ROWS = 128
BAND_PIXELS = 128 * 1920
MIN_BAND_ROWS = 16
# With a halo, a band's own rows are at least this many times the halo, so that the rows read
# twice (the halo) cost at most half as much again as the band itself. Not where the halo is
# read and not filtered (``Footprint.halo_read_only``: the large Gaussian): there the halo costs
# memory only, and the bands keep the pixel budget.
HALO_FACTOR = 4
# Frames rendered together, band by band, when the chain is temporal: the neighbours of the
# frames at a group's ends are read again by the next group, (group + 2 radius) / group times
# the W reads of a frame at a time.
GROUP_FRAMES = 8
# For a video, each frame of a group holds its whole picture (8-bit codes, then planes) until
# the encoder takes it, and finished groups wait for their turn: smaller groups (measured at 4K,
# temporal, 24 frames: groups of 8 added 385 MB to the encoder's part).
GROUP_FRAMES_VIDEO = 2


def whole_frames_forced() -> bool:
    return os.environ.get(WHOLE_FRAMES_ENV, "") not in ("", "0")


def chunk_rows(inputs: Mapping[str, InputPlan]) -> int:
    """Rows of the inputs' compression chunks (EXR PIZ/DWA chunks are 32 or 256 rows)."""
    chunk = 1
    for plan in inputs.values():
        for props in list(plan.props.values())[:1]:
            rows = cast(SupportsInt, dict(props.attributes).get("oiio:RowsPerChunk", 1))  # an int attribute
            chunk = max(chunk, int(rows or 1))
    return chunk


def chains_footprint(chains: Sequence[Chain], height: int, width: int) -> Footprint:
    """The footprint of the weights' chains on frames of ``height x width``: the largest halo;
    whole-frame (named by its filter) if one of them is; ``halo_read_only`` if it is for every
    chain (each chain runs on the rows of the largest halo)."""
    rows, read_only = 0, True
    for chain in chains:
        if not chain:
            continue
        fp = chain.footprint(height, width)
        if fp.whole_frame:
            return fp
        rows, read_only = max(rows, fp.rows), read_only and fp.halo_read_only
    return Footprint(rows=rows, halo_read_only=read_only and rows > 0)


def whole_frame_reason(chains: Sequence[Chain], height: int, width: int) -> str | None:
    """Why frames of these chains go through whole, naming the filter (None: in bands)."""
    if whole_frames_forced():
        return f"{WHOLE_FRAMES_ENV} is set"
    fp = chains_footprint(chains, height, width)
    if fp.whole_frame:
        return f"{fp.by}: {fp.reason}"
    return None


def whole_weights(chains: Sequence[Chain], height: int, width: int) -> tuple[int, ...]:
    """The weights (indices) whose chains need the whole frame: their filtered weight is made
    whole, T0, T1, the other weights and the blend still go in bands."""
    return tuple(k for k, chain in enumerate(chains) if chain and chain.footprint(height, width).whole_frame)


def band_chains(chains: Sequence[Chain], height: int, width: int) -> list[Chain]:
    """The chains that run in bands: those of :func:`whole_weights` as none (their weights
    come filtered, whole)."""
    whole = whole_weights(chains, height, width)
    return [Chain() if k in whole else chain for k, chain in enumerate(chains)]


def frames_through(chains: Sequence[Chain], height: int, width: int, chunk: int = 1) -> str:
    """How frames of these chains go through, in words, for ``inspect``: in bands, or with the
    weights whose chains need the whole frame made whole (naming the filter and why), or whole."""
    if whole_frames_forced():
        return f"whole frames ({WHOLE_FRAMES_ENV} is set)"
    layout = BandLayout.of(band_chains(chains, height, width), height, width, chunk)
    reason = whole_frame_reason(chains, height, width)
    if reason is None:
        return layout.describe()
    return f"W whole ({reason}); T0, T1 and the blend {layout.describe()}"


@dataclass(frozen=True)
class BandLayout:
    """How the frames of a plan are cut: ``rows`` own rows per band (the last one shorter),
    ``halo`` rows read above and below for the chain, ``radius`` frames of neighbours."""

    rows: int
    halo: int
    radius: int
    blend_rows: int  # rows blended and written at a time (``rows`` or fewer)

    @classmethod
    def of(cls, chains: Sequence[Chain], height: int, width: int, chunk_rows: int = 1) -> BandLayout:
        """Bands of ``BAND_PIXELS`` pixels (``BAND_ROWS`` at most), at least ``HALO_FACTOR``
        halos high unless the halo is read only, in whole compression chunks (``chunk_rows``:
        EXR PIZ/DWA chunks are 32 or 256 rows)."""
        fp = chains_footprint(chains, height, width)
        halo = fp.rows
        budget = min(BAND_ROWS, max(MIN_BAND_ROWS, BAND_PIXELS // max(1, width)))
        budget = -(-budget // chunk_rows) * chunk_rows
        least = 0 if fp.halo_read_only else HALO_FACTOR * halo
        rows = -(-max(budget, least) // chunk_rows) * chunk_rows
        radius = max((chain.radius_frames for chain in chains if chain), default=0)
        return cls(rows=rows, halo=halo, radius=radius, blend_rows=budget)

    def describe(self) -> str:
        """The layout in words, for ``inspect``."""
        text = f"in bands of {self.rows} rows"
        if self.halo:
            text += f", reading {self.halo} rows above and below"
        if self.radius:
            text += ", temporal filters over groups of frames"
        return text

    def spans(self, height: int) -> list[tuple[int, int, int, int]]:
        """``(y0, y1, a, b)`` per band: its own rows and the rows the chain reads."""
        return list(band_spans(height, self.rows, self.halo))

    def groups(self, frames: Sequence[int], workers: int, *, video: bool = False) -> list[tuple[int, ...]]:
        """The frames in the groups rendered band by band together: one frame each without a
        temporal filter; else runs of up to ``GROUP_FRAMES`` (``GROUP_FRAMES_VIDEO`` for a
        video), at least one per worker."""
        if self.radius == 0:
            return [(f,) for f in frames]
        most = GROUP_FRAMES_VIDEO if video else GROUP_FRAMES
        size = max(1, min(most, math.ceil(len(frames) / max(1, workers))))
        return [tuple(frames[i : i + size]) for i in range(0, len(frames), size)]


class RowWindow:
    """Rows of one input's frame read forward from its file, kept from a row on (the halo of the
    next band): ``rows(a, b)`` reads only what it does not hold yet. Rows asked for again after
    they were let go (a neighbour's guide) are read again from a second reader."""

    def __init__(self, loader: InputLoader, frame: int, reader: SharedRowReader | None = None):
        self._loader, self._frame = loader, frame
        self._bands = Bands(loader, frame, reader)
        self._start = self._end = 0
        self._pixels: np.ndarray | None = None
        self._bounded = True

    @property
    def nonfinite(self) -> int:
        """NaN/Inf replaced in the rows read so far (each row counted once)."""
        return self._bands.nonfinite

    def rows(self, a: int, b: int) -> DecodedFrame:
        """Rows ``[a, b)`` of the frame, a view to be read and not modified."""
        channels = self._loader.plan.colour_channels
        if a < self._start:
            again = Bands(self._loader, self._frame)
            try:
                decoded = again.rows(a, b)
            finally:
                again.close()
            return replace(decoded, shared=True)
        if b > self._end:
            fresh = self._bands.rows(max(a, self._end), b)
            self._bounded = self._bounded and fresh.bounded
            if self._pixels is None or a >= self._end:
                self._pixels, self._start = fresh.pixels, max(a, self._end)
            else:
                kept = self._pixels[a - self._start :]
                self._pixels, self._start = np.concatenate([kept, fresh.pixels]), a
            self._end = b
        assert self._pixels is not None, "rows were read"
        view = self._pixels[a - self._start : b - self._start]
        return DecodedFrame(view, channels, 0, shared=True, bounded=self._bounded)

    def keep_from(self, row: int) -> None:
        """Let go of the rows above ``row``."""
        if self._pixels is None or row <= self._start:
            return
        if row >= self._end:
            self._pixels, self._start = None, self._end
        else:
            self._pixels, self._start = self._pixels[row - self._start :], row

    def close(self) -> None:
        self._bands.close()


class _Windows:
    """The row windows of a group's frames and their neighbours, opened on first use; inputs that
    read one file at a frame (the lights of one multilayer W) read it through one reader."""

    def __init__(self, loaders: Mapping[str, InputLoader]):
        self._loaders = loaders
        self._open: dict[tuple[int, str], RowWindow] = {}
        shared = {id(loader.shared_reads): loader.shared_reads for loader in loaders.values()}
        self._shares = RowShares(shared.popitem()[1] if len(shared) == 1 else None)

    def __call__(self, frame: int, label: str) -> RowWindow:
        key = (frame, label)
        window = self._open.get(key)
        if window is None:
            loader = self._loaders[label]
            reader = self._shares.reader(label, frame) if loader.plan.source_frame(frame) is not None else None
            window = self._open[key] = RowWindow(loader, frame, reader)
        return window

    def nonfinite(self, frame: int, labels: Sequence[str]) -> dict[str, int]:
        counts = {label: self._open[(frame, label)].nonfinite for label in labels if (frame, label) in self._open}
        return {label: n for label, n in counts.items() if n}

    def keep_from(self, row: int, frame: int | None = None) -> None:
        for (f, _), window in self._open.items():
            if frame is None or f == frame:
                window.keep_from(row)
        self._shares.keep_from(row, frame)

    def close(self) -> None:
        for window in self._open.values():
            window.close()
        self._shares.close()


ContextFactory = Callable[..., FrameContext]
Blend = Callable[..., dict]
#: ``(frame, label)`` -> a weight after its chain on the whole frame, and the NaN/Inf its
#: decoding replaced.
WholeWeight = Callable[[int, str], tuple[np.ndarray, int]]


class BandedFrames:
    """Renders groups of frames band by band into their sinks (see the module's docstring).

    ``specs`` are the inputs (a base, paintings, weights) and ``chains`` the weights' chains;
    ``make_context(frame, guides, neighbours, neighbour_guides=...)`` is the whole frame's
    FrameContext, ``blend(frame, layers, guides, keep_inputs=..., filtered=...)`` the
    renderer's blend of a band (layers in the order of the specs, each weight after its chain
    or None), ``open_sink(frame)`` a frame's sink. The weights labelled in ``whole`` (their
    chains need the whole frame, and ``chains`` holds none for them) come filtered whole from
    ``whole_weight`` once per frame and are cut into the bands: only they are held whole.
    """

    def __init__(
        self,
        specs: Inputs,
        chains: Sequence[Chain],
        timeline: Sequence[int],
        size: tuple[int, int],
        layout: BandLayout,
        loaders: Mapping[str, InputLoader],
        *,
        make_context: ContextFactory,
        blend: Blend,
        open_sink: Callable[[int], FrameSink],
        whole: frozenset[str] = frozenset(),
        whole_weight: WholeWeight | None = None,
    ):
        self.specs, self.chains = specs, tuple(chains)
        self.whole, self.whole_weight = whole, whole_weight
        self.labels = tuple(spec.label for spec in specs)
        self.timeline, self.layout = tuple(timeline), layout
        self.width, self.height = size
        self.loaders = loaders
        self.make_context, self.blend, self.open_sink = make_context, blend, open_sink

    def render(self, frames: Sequence[int]) -> list[tuple[int, list | None, dict]]:
        """Render ``frames`` band by band; ``(frame, video planes or None, NaN/Inf counts)``
        per frame, in order."""
        windows = _Windows(self.loaders)
        sinks: dict[int, FrameSink] = {}
        # The weights filtered whole, and the NaN/Inf their decoding replaced, by frame.
        whole: dict[int, dict[str, np.ndarray]] = {}
        counts: dict[int, dict[str, int]] = {}
        try:
            for frame in frames:
                sinks[frame] = self.open_sink(frame)
            for frame in frames:
                whole[frame], counts[frame] = self._whole_weights(frame)
            spans = self.layout.spans(self.height)
            for j, (y0, y1, a, b) in enumerate(spans):
                stages = [
                    self._band_stage(windows, a, b, chain, spec.label) if chain else None
                    for spec, chain in zip(self.specs.weights, self.chains, strict=True)
                ]
                next_a = spans[j + 1][2] if j + 1 < len(spans) else self.height
                for frame in frames:
                    try:
                        self._write_band(frame, windows, stages, (y0, y1, a, b), sinks[frame], whole[frame])
                    except BaryCompError as exc:
                        if exc.frame is None:
                            exc.frame = frame
                        raise
                    windows.keep_from(next_a, frame)
                windows.keep_from(next_a)
            results = []
            for frame in frames:
                del whole[frame]
                sink = sinks.pop(frame)
                nonfinite = {**windows.nonfinite(frame, self.labels), **counts[frame]}
                results.append((frame, sink.close(), nonfinite))
            return results
        finally:
            for sink in sinks.values():
                sink.abort()
            windows.close()

    def _whole_weights(self, frame: int) -> tuple[dict[str, np.ndarray], dict[str, int]]:
        """The weights of ``whole`` after their chains on the whole ``frame``, and the NaN/Inf
        their decoding replaced (where any)."""
        weights, counts = {}, {}
        for label in sorted(self.whole):
            assert self.whole_weight is not None, "weights made whole need whole_weight"
            weights[label], count = self.whole_weight(frame, label)
            if count:
                counts[label] = count
        return weights, counts

    def _write_band(
        self,
        frame: int,
        windows: _Windows,
        stages: Sequence[WStage | None],
        span: tuple[int, int, int, int],
        sink: FrameSink,
        whole: Mapping[str, np.ndarray],
    ) -> None:
        """Filter one band of one frame's weights, then blend and write it in strips of
        ``layout.blend_rows`` (a band as high as a large halo needs would hold the inputs and
        the composite of all its rows at once); ``whole``: weights filtered whole already."""
        y0, y1, a, b = span
        filtered: list[np.ndarray | None] = []
        for spec, stage in zip(self.specs.weights, stages, strict=True):
            if spec.label in whole:
                filtered.append(whole[spec.label][y0:y1])
                continue
            if stage is None:
                filtered.append(None)
                continue
            w = windows(frame, spec.label).rows(a, b)
            guides = self._band_guides(windows, frame, spec.label, a, b)
            filtered.append(stage(frame, guides, w=w.pixels)[y0 - a : y1 - a])
        for s0 in range(y0, y1, self.layout.blend_rows):
            s1 = min(y1, s0 + self.layout.blend_rows)
            # A weight filtered whole is not read again: its filtered rows stand for it.
            layers = [
                DecodedFrame(whole[label][s0:s1], whole[label].shape[2], 0, shared=True)
                if label in whole
                else windows(frame, label).rows(s0, s1)
                for label in self.labels
            ]
            own = [None if f is None else f[s0 - y0 : s1 - y0] for f in filtered]
            sink.write(s0, self.blend(frame, layers, None, keep_inputs=False, filtered=own))

    def _band_guides(self, windows: _Windows, frame: int, weight: str, a: int, b: int) -> LazyImages:
        """The guide images of a weight's rows ``[a, b)``, read when a filter asks: the base
        (t0), the first painting (t1) and the weight itself (w)."""
        base, painting = self.specs.base.label, self.specs.paintings[0].label
        return guide_images(
            lambda: windows(frame, base).rows(a, b).colour,
            lambda: windows(frame, painting).rows(a, b).colour,
            lambda: windows(frame, weight).rows(a, b).pixels,
        )

    def _band_stage(self, windows: _Windows, a: int, b: int, chain: Chain, weight: str) -> WStage:
        """The W stage of one weight's rows ``[a, b)`` in every frame: its memo of neighbours'
        bands lives as long as the band."""

        def band_context(*args, **kwargs) -> FrameContext:
            return replace(self.make_context(*args, **kwargs), row0=a, frame_height=self.height)

        return WStage(
            chain,
            self.timeline,
            lambda g: windows(g, weight).rows(a, b).pixels,
            band_context,
            lambda g: self._band_guides(windows, g, weight, a, b),
        )
