"""The contract between the W filters and the pipeline.

A filter is a small frozen dataclass. Calling it maps one W frame to a new W frame:

    w_out = filt(w, ctx)

``w`` is a float32 ``H x W x C`` array (C is 1 or 3; alpha never reaches a filter) in the
pipeline's working space. ``ctx`` tells the filter which frame it is on and how W is encoded, so
that each filter can move W into the colour space where its operation makes sense and back.
Filters never modify ``w`` in place and always return float32 of the same shape.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import ClassVar

import numpy as np

from bary_comp.settings import BlendSpace

from .errors import FilterError

#: Linear Rec.709 / sRGB primaries, D65 white: the default working primaries.
REC709_TO_XYZ = np.array(
    [
        [0.4123908, 0.3575843, 0.1804808],
        [0.2126390, 0.7151687, 0.0721923],
        [0.0193308, 0.1191948, 0.9505322],
    ],
    dtype=np.float64,
)

_EMPTY: Mapping = MappingProxyType({})


@dataclass(frozen=True)
class FrameContext:
    """Per-frame facts a filter may use; built by the pipeline, never by a filter.

    frame:
        The frame number. Seeded filters derive their random state from ``(seed, frame)`` only,
        so a frame's pattern is the same whatever the order, chunking or parallelism of the run.
    blend_space:
        ``"linear"``: W holds scene-linear values. ``"display"``: W holds sRGB-encoded values.
    rgb_to_xyz:
        3x3 matrix from the working RGB primaries to CIE XYZ (D65).
    guides:
        Working-space images of the same frame by name (``"t0"``, ``"t1"``, ``"w"``), for
        edge-aware filters. Lazily loaded: only access what you need.
    neighbours:
        For temporal filters only (computed on first access: read only what you need): offset ->
        W as produced by the filters before this one, for
        the offsets ``-radius_frames..radius_frames`` that exist in the sequence (offset 0 is the
        current frame). Offsets beyond the ends of the sequence are absent.
    neighbour_guides:
        For temporal filters only: offset -> the guides of that frame (as ``guides``, lazily
        loaded), for the same offsets as ``neighbours``.
    row0:
        The frame row that row 0 of ``w`` is, when ``w`` is a band of rows of the frame (see
        ``filters.bands``); ``guides`` and ``neighbours`` then hold the same rows. 0: the top.
    frame_height:
        The height in rows of the whole frame; 0 (the default) means ``w`` is the whole frame.
        Positional and seeded patterns (dither thresholds, halftone screens, grain, paper)
        are laid on the frame by these two, so a band gets the rows of the frame's pattern.
    """

    frame: int = 0
    blend_space: BlendSpace | str = BlendSpace.linear
    rgb_to_xyz: np.ndarray = field(default_factory=lambda: REC709_TO_XYZ)
    # default_factory: Python >= 3.11 rejects unhashable (mappingproxy) plain defaults.
    guides: Mapping[str, np.ndarray] = field(default_factory=lambda: _EMPTY)
    neighbours: Mapping[int, np.ndarray] = field(default_factory=lambda: _EMPTY)
    neighbour_guides: Mapping[int, Mapping[str, np.ndarray]] = field(default_factory=lambda: _EMPTY)
    row0: int = 0
    frame_height: int = 0

    def rows_of(self, band_height: int) -> tuple[int, int]:
        """``(row0, frame height)`` of a ``w`` of ``band_height`` rows under this context."""
        height = self.frame_height or band_height
        if self.row0 < 0 or self.row0 + band_height > height:
            raise FilterError(
                f"a band of {band_height} rows from row {self.row0} does not fit a frame of {height} rows"
            )
        return self.row0, height

    def neighbour_frames(self, name: str, w: np.ndarray, radius_frames: int) -> list[tuple[int, np.ndarray]]:
        """``(offset, float32 W)`` of the neighbours within ``radius_frames`` that exist, nearest
        offsets in order, each checked to be a float array of ``w``'s shape (else a
        :class:`FilterError` naming the filter ``name`` and the offset)."""
        out = []
        for off in range(-radius_frames, radius_frames + 1):
            if off == 0 or off not in self.neighbours:
                continue
            nb = self.neighbours[off]
            if not isinstance(nb, np.ndarray) or nb.shape != w.shape or nb.dtype.kind != "f":
                raise FilterError(
                    f"{name}: neighbour {off:+d} must be a float array of W's shape {w.shape}, "
                    f"got {getattr(nb, 'shape', type(nb).__name__)}"
                )
            out.append((off, nb.astype(np.float32, copy=False)))
        return out


DEFAULT_CONTEXT = FrameContext()


@dataclass(frozen=True)
class Footprint:
    """Which rows of W a filter reads to write a band of rows (see docs/filters-in-bands.md).

    rows:
        The halo: rows above and below a band that the filter reads. Applied to rows
        ``[y0 - rows, y1 + rows)`` (clipped at the frame's edges) and cropped to ``[y0, y1)``,
        the filter gives its whole-frame result on those rows. 0 for pointwise and positional
        filters.
    whole_frame:
        The filter needs the whole frame (a global statistic, a sequential scan, optical flow
        on a downscaled frame); ``reason`` says why and ``by`` names the filter.
    finite_only:
        The band form holds for frames without NaN/Inf only: a non-finite pixel is filled with
        its channel's finite mean over the whole frame before its neighbours read it.
    halo_read_only:
        The filter reads its halo rows but filters only the rows it makes exact, so a short
        band costs it no more per row than a tall one (the band form of the large Gaussian).
        A chain of several filters never is: a filter before another one filters the later
        one's halo, and a filter after the large Gaussian works on the band's halo rows too.
    """

    rows: int = 0
    whole_frame: bool = False
    reason: str = ""
    by: str = ""
    finite_only: bool = False
    halo_read_only: bool = False

    @property
    def pointwise(self) -> bool:
        """No halo and no whole frame: a band needs only its own rows."""
        return self.rows == 0 and not self.whole_frame

    def then(self, other: Footprint) -> Footprint:
        """The footprint of this filter followed by ``other``: the halos add up; the first
        whole-frame filter makes (and is named by) the whole-frame footprint."""
        if self.whole_frame:
            return replace(self, finite_only=self.finite_only or other.finite_only)
        if other.whole_frame:
            return replace(other, finite_only=self.finite_only or other.finite_only)
        return Footprint(rows=self.rows + other.rows, finite_only=self.finite_only or other.finite_only)


def whole_frame(by: str, reason: str) -> Footprint:
    return Footprint(whole_frame=True, reason=reason, by=by)


class Filter:
    """Base of every W filter (subclasses are ``@dataclass(frozen=True)``).

    Subclasses set ``name`` (the filtergraph name), implement ``apply`` and, when temporal,
    override ``radius_frames``. ``pointwise`` filters compute each pixel from W at that pixel
    alone (no neighbours, positions, guides or frame number), so the pipeline may run them on
    bands of rows instead of whole frames. Other filters declare in :meth:`footprint` the halo
    of rows a band needs (or that they need the whole frame), and read where a band lies from
    ``ctx.row0`` and ``ctx.frame_height`` (see docs/filters-in-bands.md).
    """

    name: ClassVar[str] = ""
    pointwise: ClassVar[bool] = False

    @property
    def radius_frames(self) -> int:
        """Neighbouring frames needed on each side (0 for spatial filters)."""
        return 0

    def footprint(self, height: int, width: int) -> Footprint:
        """Rows this filter reads around a band of frames of ``height x width`` px. Pointwise
        filters need none; any other filter is whole-frame unless it declares its halo."""
        if self.pointwise:
            return Footprint()
        return whole_frame(self.name, "no band form declared")

    def preflight(self, width: int, height: int) -> None:
        """Check what the filter reads besides W (a texture file) for frames of this size, before
        frame one; raise FilterError naming the file. Nothing to check by default."""

    def apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        raise NotImplementedError

    def __call__(self, w: np.ndarray, ctx: FrameContext | None = None) -> np.ndarray:
        return self.apply(w, DEFAULT_CONTEXT if ctx is None else ctx)
