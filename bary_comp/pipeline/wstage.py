"""The W stage of the pipeline: W is read, then filtered by the chain, then used.

Temporal filters see their neighbours as produced by the filters before them. Those
intermediate frames are computed once and shared between the frames that need them (also
across worker threads), and windows stop at the ends of the whole sequence, not at the ends of
the frames being rendered, so a chunk of a sequence renders exactly as in a full run.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Future
from types import MappingProxyType
from typing import Any

import numpy as np

from bary_comp.filters.base import Filter, FrameContext
from bary_comp.pipeline.once import compute_once

Loader = Callable[[int], np.ndarray]
ContextFactory = Callable[..., FrameContext]


class LazyImages(Mapping):
    """Images by key (guides by name, neighbours by offset), loaded on first access: most
    filters never look at the guides, and a carried pattern needs one neighbour of its window."""

    def __init__(self, loaders: Mapping[Any, Callable[[], np.ndarray]]):
        self._loaders = dict(loaders)
        self._values: dict = {}

    def __getitem__(self, key) -> np.ndarray:
        if key not in self._values:
            self._values[key] = self._loaders[key]()
        return self._values[key]

    def __contains__(self, key) -> bool:
        return key in self._loaders  # without loading it

    def __iter__(self):
        return iter(self._loaders)

    def __len__(self) -> int:
        return len(self._loaders)


def guide_images(t0: Callable[[], np.ndarray], t1: Callable[[], np.ndarray], w: Callable[[], np.ndarray]) -> LazyImages:
    """The guides a weight's chain may ask for, each read on first access: the base (``t0``),
    the first painting (``t1``) and the weight being filtered (``w``)."""
    return LazyImages({"t0": lambda: np.ascontiguousarray(t0()), "t1": lambda: np.ascontiguousarray(t1()), "w": w})


class WStage:
    """Evaluate a filter chain on W for any frame of ``timeline``.

    ``load_w(frame)`` returns the raw W of a frame; ``make_context(frame, guides, neighbours,
    neighbour_guides=...)`` builds the FrameContext; ``guides_for(frame)`` the (lazily loaded)
    guide images of a frame.
    """

    def __init__(
        self,
        chain,
        timeline: Sequence[int],
        load_w: Loader,
        make_context: ContextFactory,
        guides_for: Callable[[int], Mapping[str, np.ndarray]],
    ):
        self._timeline = tuple(timeline)
        self._index = {f: i for i, f in enumerate(self._timeline)}
        self._load_w = load_w
        self._make_context = make_context
        self._guides_for = guides_for
        # Segments: the spatial filters before the first temporal one, then each temporal
        # filter with the spatial filters that follow it.
        self._segments: list[tuple[Filter | None, tuple[Filter, ...]]] = [(None, ())]
        for filt in chain:
            if filt.radius_frames > 0:
                self._segments.append((filt, ()))
            else:
                temporal, spatial = self._segments[-1]
                self._segments[-1] = (temporal, spatial + (filt,))
        self.radius = sum(f.radius_frames for f in chain)
        self._memo: dict[tuple[int, int], Future] = {}
        self._lock = threading.Lock()

    def __call__(
        self, frame: int, guides: Mapping[str, np.ndarray] | None = None, w: np.ndarray | None = None
    ) -> np.ndarray:
        """W of ``frame`` after the chain; ``w`` is the frame's raw W when the caller has it."""
        return self._value(len(self._segments) - 1, frame, guides, w)

    @property
    def held(self) -> int:
        """Intermediate frames held for temporal filters (bounded by the releases below)."""
        return len(self._memo)

    def release_before(self, frame: int) -> None:
        """Forget intermediate frames that no frame from ``frame`` on can need."""
        if not self._memo:
            return
        cutoff = self._index.get(frame, 0) - self.radius
        with self._lock:
            for key in [k for k in self._memo if self._index[k[1]] < cutoff]:
                del self._memo[key]

    def release_outside(self, frame: int, window: int) -> None:
        """Forget intermediate frames that no frame within ``window`` frames of ``frame`` can
        need: a player that loops or jumps back keeps a bounded memo."""
        if not self._memo:
            return
        i = self._index.get(frame, 0)
        lo, hi = i - window - self.radius, i + window + self.radius
        with self._lock:
            for key in [k for k in self._memo if not lo <= self._index[k[1]] <= hi]:
                del self._memo[key]

    def _value(self, segment: int, frame: int, guides, w=None) -> np.ndarray:
        if segment == len(self._segments) - 1:
            # The final output is not shared: only the inputs of temporal filters are memoised.
            return self._compute(segment, frame, guides, w)
        value, _ = compute_once(
            self._memo, self._lock, (segment, frame), lambda: self._compute(segment, frame, guides, w)
        )
        return value

    def _compute(self, segment: int, frame: int, guides, w=None) -> np.ndarray:
        temporal, spatial = self._segments[segment]
        frame_guides = guides if guides is not None else self._guides_for(frame)
        if temporal is None:
            w = self._load_w(frame) if w is None else w
        else:
            i = self._index[frame]
            r = temporal.radius_frames
            window = self._timeline[max(0, i - r) : i + r + 1]
            loaders, neighbour_guides = {}, {}
            for g in window:
                own = g == frame
                loaders[self._index[g] - i] = lambda g=g, own=own, raw=w: self._value(
                    segment - 1, g, guides if own else None, raw if own else None
                )
                neighbour_guides[self._index[g] - i] = frame_guides if own else self._guides_for(g)
            neighbours = LazyImages(loaders)
            w = neighbours[0]
            ctx = self._make_context(
                frame, frame_guides, neighbours, neighbour_guides=MappingProxyType(neighbour_guides)
            )
            w = temporal(w, ctx)
        if spatial:
            ctx = self._make_context(frame, frame_guides, MappingProxyType({}))
            for filt in spatial:
                w = filt(w, ctx)
        return w
