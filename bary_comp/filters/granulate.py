"""Pigment granulation: grainy W where a wash is partly covered, clean where it is empty or full."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import colour
from ._motion import (
    ModulatingPattern,
    anchor_param,
    boil_param,
    flow_guide_param,
    motion_param,
    pattern_rows,
)
from .base import FrameContext
from .grain import grain_texture
from .params import param


@dataclass(frozen=True)
class Granulate(ModulatingPattern):
    """Pigment granulation: ``v + strength * g * 4 c (1 - c)``, ``c = clip(v, 0, 1)``.

    Pigment settles in clumps where a wash is thin or medium, so the texture ``g`` (zero-mean,
    unit-std clumps of size ``scale_px``: :func:`filters.grain.grain_texture` of
    ``(seed, pattern frame)``) is strongest at half coverage and vanishes at W = 0 and W = 1
    (paper and full wash stay clean). Motion (see filters._motion): ``fixed`` (default),
    ``boil`` or ``flow``.

    Colour space: display-encoded values (values may leave [0, 1], the pipeline clamps).
    Identity: ``strength=0``; also W = 0 and W = 1 everywhere. Per-pixel given the texture: NaN
    stays in its own pixel, +/-Inf stay as they are.
    """

    name: ClassVar[str] = "granulate"
    colour_space: ClassVar[str] = "display-encoded (sRGB) values"
    identity: ClassVar[str] = "strength=0 (and W = 0 or 1 everywhere)"

    strength: float = param(0.3, "granulation at half coverage (standard deviation)", unit="value", range=(0.0, 1.0))
    scale_px: float = param(2.0, "pigment clump size (blur sigma of the noise)", unit="px", range=(0.25, 32.0))
    seed: int = param(0, "random seed", range=(0, 2**32 - 1))
    motion: str = motion_param("fixed")
    boil_frames: int = boil_param()
    anchor_frames: int = anchor_param()
    flow_guide: str = flow_guide_param()

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.strength == 0.0:
            return w.copy()
        g = pattern_rows(self, w, ctx, lambda h, wd, frame: grain_texture(h, wd, self.scale_px, self.seed, frame))
        d = colour.to_display(w, ctx)
        c = np.clip(d, 0.0, 1.0)
        amount = np.float32(4.0 * self.strength) * c * (np.float32(1.0) - c)
        out = d + amount * g[:, :, None]
        # Inf * 0 is NaN: an infinite pixel stays as it is.
        return colour.from_display(np.where(np.isinf(d), d, out), ctx)


def granulate(
    w: np.ndarray,
    strength: float = 0.3,
    scale_px: float = 2.0,
    seed: int = 0,
    motion: str = "fixed",
    boil_frames: int = 1,
    anchor_frames: int = 8,
    flow_guide: str = "w",
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Granulate`."""
    return Granulate(strength, scale_px, seed, motion, boil_frames, anchor_frames, flow_guide)(w, ctx)
