"""Edge darkening of washes: W darker where it changes, as pigment gathers at a wash's rim."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import colour
from ._neighbourhood import as3d, fill_nonfinite, nonfinite_mask, restore_nonfinite
from .base import Footprint, FrameContext
from .params import ParamFilter, param


def edge_radius_px(width_px: float) -> int:
    """Radius of the Gaussian kernel used (``ceil(4 sigma)``): pixels farther than this from
    any change of W are not touched."""
    return int(math.ceil(4.0 * width_px))


@dataclass(frozen=True)
class DarkenEdges(ParamFilter):
    """Darken W near its edges: ``d * (1 - strength * min(1, 2 |G(d) - d|))``.

    ``d`` is W display-encoded, ``G`` a Gaussian blur of sigma ``width_px`` (kernel radius
    ``ceil(4 width_px)``, reflected borders), per channel. ``|G(d) - d|`` is zero where W is
    flat or a plain ramp (a Gaussian keeps linear functions), so only pixels within the kernel
    radius of a change of W's slope move, toward T0, most at a step (half a step's height gives
    the full ``strength``).

    Colour space: display-encoded values. Identity: ``strength=0``; also any W that is flat or
    linear across the frame. Non-finite pixels keep their value and count as their channel's
    finite mean for their neighbours.
    """

    name: ClassVar[str] = "darken_edges"
    colour_space: ClassVar[str] = "display-encoded (sRGB) values"
    identity: ClassVar[str] = "strength=0"

    strength: float = param(0.5, "darkening at a step (fraction of W removed)", unit="fraction", range=(0.0, 1.0))
    width_px: float = param(2.0, "rim width (Gaussian sigma)", unit="px", range=(0.25, 32.0))

    def footprint(self, height: int, width: int) -> Footprint:
        """Halo: the kernel radius ``ceil(4 width_px)``; bit-identical on finite frames (a
        non-finite pixel is filled with the frame's mean for its neighbours)."""
        if self.strength == 0.0:
            return Footprint()
        return Footprint(rows=edge_radius_px(self.width_px), finite_only=True)

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.strength == 0.0:
            return w.copy()
        import cv2

        d = colour.to_display(w, ctx)
        bad = nonfinite_mask(d)
        src = np.ascontiguousarray(fill_nonfinite(d, bad))
        k = 2 * edge_radius_px(self.width_px) + 1
        g = as3d(cv2.GaussianBlur(src, (k, k), self.width_px, sigmaY=self.width_px, borderType=cv2.BORDER_REFLECT))
        e = np.minimum(np.float32(1.0), np.float32(2.0) * np.abs(g - src))
        out = src * (np.float32(1.0) - np.float32(self.strength) * e)
        return colour.from_display(restore_nonfinite(out, d, bad), ctx)


def darken_edges(
    w: np.ndarray,
    strength: float = 0.5,
    width_px: float = 2.0,
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`DarkenEdges`."""
    return DarkenEdges(strength, width_px)(w, ctx)
