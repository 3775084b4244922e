"""How the pattern of a pattern-drawing filter (dither, halftone, grain, paper, granulate) moves.

Every such filter declares the fields ``motion``, ``boil_frames``, ``anchor_frames`` and
``flow_guide`` (the ``*_param`` functions here) and asks :func:`pattern_time` which pattern to
draw:

- ``fixed``: the pattern of frame 0 on every frame, fixed to the screen;
- ``boil``: a new pattern every ``boil_frames`` frames (1: every frame; 2: "on twos"), the
  pattern of frame ``f - f mod boil_frames``;
- ``flow``: the fixed pattern (frame 0's) is laid on the screen at an anchor frame
  ``a = f - f mod anchor_frames`` and carried to frame ``f`` along the optical flow from ``f`` to
  ``a`` of W (as the preceding filters give it; ``flow_guide=w``) or of T1 (``flow_guide=t1``:
  the lit painting, textured where W is flat), so it moves with the objects. The pattern at
  ``f`` depends only on frames ``f`` and ``a``, at most ``anchor_frames - 1`` frames back: a
  chunk of a render reads what it needs and no state runs from the start of the sequence. Every
  ``anchor_frames`` frames the pattern re-anchors: where nothing moves it is the same pattern
  again (no pop), on moving objects it jumps back to the screen's. When the anchor lies before
  the first frame of the sequence, the first frame is the anchor.
"""

from __future__ import annotations

import numpy as np

from ._flow import flow_field, sample_along
from .base import Footprint, FrameContext, whole_frame
from .errors import FilterError
from .params import ParamFilter, param

MOTIONS = ("fixed", "flow", "boil")


def motion_param(default: str):
    return param(default, "pattern in time: fixed to the screen, carried by the flow of W, or redrawn", choices=MOTIONS)


def boil_param():
    return param(1, "boil: a new pattern every this many frames (2 = on twos)", unit="frames", range=(1, 48))


def anchor_param():
    return param(8, "flow: frames between re-anchorings of the carried pattern", unit="frames", range=(2, 24))


def flow_guide_param():
    return param("w", "flow: the image whose optical flow carries the pattern", choices=("w", "t1"))


def motion_radius(filt) -> int:
    """Neighbouring frames a filter with these fields needs on each side."""
    return filt.anchor_frames - 1 if filt.motion == "flow" else 0


def motion_footprint(filt, rows: int = 0) -> Footprint:
    """Footprint of a pattern-drawing filter: ``rows`` of halo, or the whole frame for
    ``motion=flow`` (the flow is computed on the whole frame, downscaled)."""
    if filt.motion == "flow":
        return whole_frame(
            filt.name, "motion=flow: the pattern is carried along optical flow computed on the whole frame, downscaled"
        )
    return Footprint(rows=rows)


class ModulatingPattern(ParamFilter):
    """A pattern that modulates W by ``strength`` (grain, granulate, paper): ``strength=0`` is
    the identity, needs no neighbour frames and has no footprint."""

    strength: float  # a param field of each subclass

    @property
    def radius_frames(self) -> int:
        return motion_radius(self) if self.strength > 0 else 0

    def footprint(self, height: int, width: int) -> Footprint:
        """No halo, bit-identical: a band takes its rows of the whole frame's pattern (which
        depends on the frame size, the settings and the pattern frame only, and is made once
        per pattern frame); ``motion=flow``: whole-frame."""
        if self.strength == 0.0:
            return Footprint()
        return motion_footprint(self)


def pattern_time(filt, w: np.ndarray, ctx: FrameContext) -> tuple[int, np.ndarray | None]:
    """``(frame whose pattern to draw, flow to sample it along or None)`` for this frame."""
    f = int(ctx.frame)
    if filt.motion == "fixed":
        return 0, None
    if filt.motion == "boil":
        return f - f % filt.boil_frames, None
    offset = -(f % filt.anchor_frames)
    present = [o for o in ctx.neighbours if offset <= o <= 0]
    offset = min(present) if present else 0
    if offset == 0:
        return 0, None
    current, anchor = _flow_images(filt, w, ctx, offset)

    return 0, flow_field(current, anchor, ctx)


def pattern_rows(filt, w: np.ndarray, ctx: FrameContext, make) -> np.ndarray:
    """The rows of ``w``'s band of a pattern that covers the whole frame, at the filter's pattern
    frame, carried along the optical flow for ``motion=flow``.

    ``make(height, width, frame)`` draws the whole frame's pattern (``H x W`` float32), so that a
    band takes the same rows of it as the whole frame does."""
    h, wd = w.shape[:2]
    row0, height = ctx.rows_of(h)
    frame, flow = pattern_time(filt, w, ctx)
    rows = make(height, wd, frame)[row0 : row0 + h]
    return rows if flow is None else sample_along(rows, flow)


def _flow_images(filt, w: np.ndarray, ctx: FrameContext, offset: int) -> tuple[np.ndarray, np.ndarray]:
    """The images of this frame and of its anchor that the flow is computed between."""
    if filt.flow_guide == "w":
        current, anchor, what = w, ctx.neighbours[offset], f"neighbour {offset:+d}"
    else:
        try:
            current, anchor = ctx.guides["t1"], ctx.neighbour_guides[offset]["t1"]
        except KeyError:
            raise FilterError(
                f"{filt.name}: flow_guide=t1 needs the pipeline's T1 of this frame and of frame "
                f"{offset:+d}, but the context has none; use flow_guide=w"
            ) from None
        what = f"T1 of frame {offset:+d}"
    for image, name in ((current, "this frame's image"), (anchor, what)):
        if not isinstance(image, np.ndarray) or image.shape[:2] != w.shape[:2] or image.dtype.kind != "f":
            raise FilterError(
                f"{filt.name}: {name} must be a float array of W's size {w.shape[:2]}, "
                f"got {getattr(image, 'shape', type(image).__name__)}"
            )
    return current.astype(np.float32, copy=False), anchor.astype(np.float32, copy=False)
