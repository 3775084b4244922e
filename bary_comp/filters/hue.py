"""Hue rotation of W."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import colour
from .base import FrameContext
from .params import ParamFilter, param


@dataclass(frozen=True)
class Hue(ParamFilter):
    """Rotate the hue of W at constant lightness and chroma.

    Colour space: ``space=oklch`` (default) rotates the hue angle in OkLCh: W is taken to linear
    light (decoded first in the display blend space), to XYZ with ``ctx.rgb_to_xyz``, to Oklab,
    rotated in the (a, b) plane and brought back. ``space=hsv`` rotates the HSV hue of the
    display-encoded values (sRGB-encoded first in the linear blend space), like After Effects'
    Hue/Saturation.

    Identity: ``shift_deg`` a multiple of 360 (0 by default for no change; the default shift is
    30). Greys and 1-channel W are never changed. Shifts add: ``hue=a,hue=b`` equals
    ``hue=a+b``. Out-of-gamut results (channels below 0 or above 1) are passed through; the
    pipeline clamps after the chain. Per-pixel: NaN/Inf stay in their own pixel.
    """

    name: ClassVar[str] = "hue"
    pointwise: ClassVar[bool] = True
    colour_space: ClassVar[str] = "OkLCh from linear light (oklch) or HSV on display-encoded values (hsv)"
    identity: ClassVar[str] = "shift_deg=0 (or any multiple of 360); 1-channel W"

    shift_deg: float = param(30.0, "hue rotation angle", unit="deg", range=(-720.0, 720.0))
    space: str = param("oklch", "colour space of the rotation", choices=("oklch", "hsv"))

    def oklab_ab_matrix(self) -> np.ndarray | None:
        """The rotation of the Oklab (a, b) plane (``space=oklch``), else None (see
        ``filters.oklab_plane``)."""
        return self._rotation() if self.space == "oklch" else None

    def _rotation(self) -> np.ndarray:
        t = math.radians(math.remainder(self.shift_deg, 360.0))
        return np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        turn = math.remainder(self.shift_deg, 360.0)
        if w.shape[2] == 1 or turn == 0.0:
            return w.copy()
        if self.space == "hsv":
            return colour.from_display(colour.hsv_hue_shift(colour.to_display(w, ctx), turn), ctx)
        lin = colour.oklab_ab_transform(colour.to_linear(w, ctx), ctx.rgb_to_xyz, self._rotation())
        return colour.from_linear(lin, ctx)


def hue(w: np.ndarray, shift_deg: float = 30.0, space: str = "oklch", *, ctx: FrameContext | None = None) -> np.ndarray:
    """Function form of :class:`Hue`."""
    return Hue(shift_deg, space)(w, ctx)
