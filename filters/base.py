"""The contract between the W filters and the pipeline.

A filter is a small frozen dataclass. Calling it maps one W frame to a new W frame:

    w_out = filt(w, ctx)

``w`` is a float32 ``H x W x C`` array (C is 1 or 3; alpha never reaches a filter) in the
pipeline's working space. ``ctx`` tells the filter which frame it is on and how W is encoded, so
that each filter can move W into the colour space where its operation makes sense and back.
Filters never modify ``w`` in place and always return float32 of the same shape.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import ClassVar, Mapping

import numpy as np

from compositor.settings import BlendSpace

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
    """

    frame: int = 0
    blend_space: BlendSpace | str = BlendSpace.linear
    rgb_to_xyz: np.ndarray = field(default_factory=lambda: REC709_TO_XYZ)
    # default_factory: Python >= 3.11 rejects unhashable (mappingproxy) plain defaults.
    guides: Mapping[str, np.ndarray] = field(default_factory=lambda: _EMPTY)
    neighbours: Mapping[int, np.ndarray] = field(default_factory=lambda: _EMPTY)
    neighbour_guides: Mapping[int, Mapping[str, np.ndarray]] = field(default_factory=lambda: _EMPTY)


DEFAULT_CONTEXT = FrameContext()


class Filter:
    """Base of every W filter (subclasses are ``@dataclass(frozen=True)``).

    Subclasses set ``name`` (the filtergraph name), implement ``apply`` and, when temporal,
    override ``radius_frames``. ``pointwise`` filters compute each pixel from W at that pixel
    alone (no neighbours, positions, guides or frame number), so the pipeline may run them on
    bands of rows instead of whole frames.
    """

    name: ClassVar[str] = ""
    pointwise: ClassVar[bool] = False

    @property
    def radius_frames(self) -> int:
        """Neighbouring frames needed on each side (0 for spatial filters)."""
        return 0

    def preflight(self, width: int, height: int) -> None:
        """Check what the filter reads besides W (a texture file) for frames of this size, before
        frame one; raise FilterError naming the file. Nothing to check by default."""

    def apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        raise NotImplementedError

    def __call__(self, w: np.ndarray, ctx: FrameContext | None = None) -> np.ndarray:
        return self.apply(w, DEFAULT_CONTEXT if ctx is None else ctx)
