"""Running a chain on bands of rows of a frame, each band with the halo its footprint needs.

:func:`run_in_bands` is the reference of the band form: it cuts a whole frame into bands,
gives each band the halo rows of the chain's :class:`~filters.base.Footprint` (clipped at the
frame's edges, where the filters' own border rules then apply as on the whole frame), runs the
chain on it under :func:`band_context` and keeps the band's own rows. Its result equals the
whole-frame result (bit for bit, or within the float32 rounding stated per filter in
docs/filters-in-bands.md).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import replace

import numpy as np

from .base import DEFAULT_CONTEXT, FrameContext
from .chain import Chain
from .errors import FilterError
from .params import prepare_w


class _Rows(Mapping):
    """A mapping of images read lazily and cut to rows ``[a, b)`` on access."""

    def __init__(self, images: Mapping, a: int, b: int, depth: int = 1) -> None:
        self._images, self._a, self._b, self._depth = images, a, b, depth

    def __getitem__(self, key):
        got = self._images[key]
        if self._depth > 1:
            return _Rows(got, self._a, self._b, self._depth - 1)
        return np.asarray(got)[self._a : self._b]

    def __iter__(self) -> Iterator:
        return iter(self._images)

    def __len__(self) -> int:
        return len(self._images)

    def __contains__(self, key) -> bool:
        return key in self._images


def band_context(ctx: FrameContext, a: int, b: int, frame_height: int) -> FrameContext:
    """``ctx`` for the rows ``[a, b)`` of a frame of ``frame_height`` rows whose whole-frame
    context is ``ctx``: guides and neighbours are cut to the same rows when read."""
    return replace(
        ctx,
        row0=ctx.row0 + a,
        frame_height=ctx.frame_height or frame_height,
        guides=_Rows(ctx.guides, a, b),
        neighbours=_Rows(ctx.neighbours, a, b),
        neighbour_guides=_Rows(ctx.neighbour_guides, a, b, depth=2),
    )


def band_spans(height: int, band_rows: int, halo_rows: int) -> Iterator[tuple[int, int, int, int]]:
    """``(y0, y1, a, b)`` per band: its own rows ``[y0, y1)`` and the rows ``[a, b)`` it reads."""
    for y0 in range(0, height, band_rows):
        y1 = min(height, y0 + band_rows)
        yield y0, y1, max(0, y0 - halo_rows), min(height, y1 + halo_rows)


def run_in_bands(chain, w: np.ndarray, ctx: FrameContext | None = None, *, band_rows: int = 64) -> np.ndarray:
    """``chain(w, ctx)`` computed band by band (``band_rows`` rows each, the last one shorter).

    A whole-frame footprint (or a ``finite_only`` one on a frame holding NaN/Inf) runs the
    chain on the whole frame instead. ``w`` is a whole frame (``ctx.frame_height`` 0).
    """
    chain = Chain(chain)
    ctx = DEFAULT_CONTEXT if ctx is None else ctx
    if isinstance(band_rows, bool) or not isinstance(band_rows, int) or band_rows < 1:
        raise FilterError(f"band_rows must be a positive integer, got {band_rows!r}")
    if ctx.frame_height:
        raise FilterError("run_in_bands takes a whole frame: its context must not be a band's")
    w = prepare_w("chain", w)
    h, wd = w.shape[:2]
    fp = chain.footprint(h, wd)
    if fp.whole_frame or (fp.finite_only and not np.isfinite(w).all()):
        return chain(w, ctx)
    out = np.empty(w.shape, np.float32)
    for y0, y1, a, b in band_spans(h, band_rows, fp.rows):
        got = chain(w[a:b], band_context(ctx, a, b, h))
        out[y0:y1] = got[y0 - a : y1 - a]
    return out
