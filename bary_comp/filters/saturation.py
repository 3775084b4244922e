"""Saturation (chroma) scaling of W."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import colour
from .base import FrameContext
from .params import ParamFilter, param


@dataclass(frozen=True)
class Saturation(ParamFilter):
    """Scale the chroma of W.

    Colour space: ``space=oklch`` (default) multiplies Oklab (a, b) by ``factor`` at constant
    lightness L (linear light -> XYZ via ``ctx.rgb_to_xyz`` -> Oklab, like :class:`Hue`);
    ``factor=0`` gives the grey of the same OkLab lightness. ``space=hsv`` scales HSV saturation
    of the display-encoded values at constant value ``v = max(r, g, b)``:
    ``v - (v - rgb) * factor`` (``factor=0`` makes every channel the maximum).

    Identity: ``factor=1``; 1-channel W is never changed. Out of gamut: large factors push
    channels below 0 or above 1; such values pass through unchanged (the pipeline clamps W to
    [0, 1] after the chain, by default). Per-pixel: NaN/Inf stay in their own pixel.
    """

    name: ClassVar[str] = "saturation"
    pointwise: ClassVar[bool] = True
    colour_space: ClassVar[str] = "Oklab chroma from linear light (oklch) or HSV on display-encoded values (hsv)"
    identity: ClassVar[str] = "factor=1; 1-channel W"

    factor: float = param(1.5, "chroma multiplier (0 = grey)", unit="x", range=(0.0, 10.0))
    space: str = param("oklch", "colour space of the scaling", choices=("oklch", "hsv"))

    def oklab_ab_matrix(self) -> np.ndarray | None:
        """The scaling of the Oklab (a, b) plane (``space=oklch``), else None (see
        ``filters.oklab_plane``)."""
        return np.eye(2) * self.factor if self.space == "oklch" else None

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if w.shape[2] == 1 or self.factor == 1.0:
            return w.copy()
        if self.space == "hsv":
            return colour.from_display(colour.hsv_saturation(colour.to_display(w, ctx), self.factor), ctx)
        lin = colour.oklab_ab_transform(colour.to_linear(w, ctx), ctx.rgb_to_xyz, np.eye(2) * self.factor)
        return colour.from_linear(lin, ctx)


def saturation(
    w: np.ndarray, factor: float = 1.5, space: str = "oklch", *, ctx: FrameContext | None = None
) -> np.ndarray:
    """Function form of :class:`Saturation`."""
    return Saturation(factor, space)(w, ctx)
