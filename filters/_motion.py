"""How the pattern of a pattern-drawing filter (dither, halftone, grain, paper, granulate) moves.

Every such filter declares the three fields ``motion``, ``boil_frames`` and ``anchor_frames``
(see :func:`motion_fields`) and asks :func:`pattern_time` which pattern to draw:

- ``fixed``: the pattern of frame 0 on every frame, fixed to the screen;
- ``boil``: a new pattern every ``boil_frames`` frames (1: every frame; 2: "on twos"), the
  pattern of frame ``f - f mod boil_frames``;
- ``flow``: the fixed pattern (frame 0's) is laid on the screen at an anchor frame
  ``a = f - f mod anchor_frames`` and carried to frame ``f`` along the optical flow of W from
  ``f`` to ``a`` (W as the preceding filters give it), so it moves with the objects. The pattern
  at ``f`` depends only on W at ``f`` and at ``a``, at most ``anchor_frames - 1`` frames back: a
  chunk of a render reads what it needs and no state runs from the start of the sequence. Every
  ``anchor_frames`` frames the pattern re-anchors: where nothing moves it is the same pattern
  again (no pop), on moving objects it jumps back to the screen's. When the anchor lies before
  the first frame of the sequence, the first frame is the anchor.
"""

from __future__ import annotations

import numpy as np

from .base import FrameContext
from .errors import FilterError
from .params import param

MOTIONS = ("fixed", "flow", "boil")


def motion_param(default: str):
    return param(default, "pattern in time: fixed to the screen, carried by the flow of W, or redrawn",
                 choices=MOTIONS)


def boil_param():
    return param(1, "boil: a new pattern every this many frames (2 = on twos)", unit="frames", range=(1, 48))


def anchor_param():
    return param(8, "flow: frames between re-anchorings of the carried pattern", unit="frames", range=(2, 24))


def motion_radius(filt) -> int:
    """Neighbouring frames a filter with these fields needs on each side."""
    return filt.anchor_frames - 1 if filt.motion == "flow" else 0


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
    anchor = ctx.neighbours[offset]
    if not isinstance(anchor, np.ndarray) or anchor.shape != w.shape or anchor.dtype.kind != "f":
        raise FilterError(
            f"{filt.name}: neighbour {offset:+d} must be a float array of W's shape {w.shape}, "
            f"got {getattr(anchor, 'shape', type(anchor).__name__)}"
        )
    from ._flow import flow_field

    return 0, flow_field(w, anchor.astype(np.float32, copy=False), ctx)
