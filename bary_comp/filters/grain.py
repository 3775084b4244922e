"""Paper-grain modulation of W."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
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
from ._random import frame_rng
from .base import FrameContext
from .params import param


@lru_cache(maxsize=2)
def grain_texture(h: int, w: int, scale_px: float, seed: int, frame: int) -> np.ndarray:
    """Zero-mean, unit-variance ``h x w`` paper-grain texture (float32, read-only), deterministic
    per frame; the last two are kept, so a fixed texture is made once per run.

    Two octaves of white noise from ``np.random.default_rng([seed, frame])`` (``standard_normal``
    float32 ``h x w``, the fine one drawn first), Gaussian-blurred with sigma ``scale_px`` and
    ``3 * scale_px`` (OpenCV's default kernel of ``round(8 sigma + 1)`` taps made odd,
    reflected borders), each normalised to unit std and mixed 1 : 0.5, so the fine tooth of
    the paper sits on a softer, cloudier variation; then zero-mean and unit std.
    """
    import cv2

    rng = frame_rng(seed, frame)
    fine = rng.standard_normal((h, w), dtype=np.float32)
    coarse = rng.standard_normal((h, w), dtype=np.float32)
    g = cv2.GaussianBlur(fine, (0, 0), scale_px, sigmaY=scale_px, borderType=cv2.BORDER_REFLECT)
    g /= np.float32(max(float(g.std()), 1e-12))
    c = cv2.GaussianBlur(coarse, (0, 0), 3 * scale_px, sigmaY=3 * scale_px, borderType=cv2.BORDER_REFLECT)
    c /= np.float32(max(float(c.std()), 1e-12))
    g += np.float32(0.5) * c
    g -= np.float32(g.mean())
    std = float(g.std())
    g = g / np.float32(std) if std > 0 else g
    g.flags.writeable = False
    return g


@dataclass(frozen=True)
class Grain(ModulatingPattern):
    """Modulate W with a paper-grain texture: ``v * (1 + strength * g)``.

    ``g`` is a zero-mean, unit-variance texture of feature size ``scale_px`` (see
    :func:`grain_texture`), the same on every channel, new on each frame and drawn from
    ``np.random.default_rng([seed, ctx.frame])`` only. Motion (see filters._motion): ``boil``
    with ``boil_frames=1`` (default) is that new texture on each frame, ``boil_frames=N`` the
    texture of ``f - f mod N``, ``fixed`` the texture of frame 0, ``flow`` the fixed
    texture carried along the optical flow of W (bilinear). Colour space: display-encoded values
    (multiplicative, so W = 0 stays 0; values may leave [0, 1], the pipeline clamps).
    Identity: ``strength=0``. Per-pixel given the texture: NaN stays in its own pixel.
    """

    name: ClassVar[str] = "grain"
    colour_space: ClassVar[str] = "display-encoded (sRGB) values"
    identity: ClassVar[str] = "strength=0"

    strength: float = param(0.3, "relative modulation (standard deviation)", unit="x", range=(0.0, 1.0))
    scale_px: float = param(1.5, "grain feature size (blur sigma of the noise)", unit="px", range=(0.25, 64.0))
    seed: int = param(0, "random seed", range=(0, 2**32 - 1))
    motion: str = motion_param("boil")
    boil_frames: int = boil_param()
    anchor_frames: int = anchor_param()
    flow_guide: str = flow_guide_param()

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.strength == 0.0:
            return w.copy()
        g = pattern_rows(self, w, ctx, lambda h, wd, frame: grain_texture(h, wd, self.scale_px, self.seed, frame))
        mod = np.float32(1.0) + np.float32(self.strength) * g
        d = colour.to_display(w, ctx)
        return colour.from_display(d * mod[:, :, None], ctx)


def grain(
    w: np.ndarray,
    strength: float = 0.3,
    scale_px: float = 1.5,
    seed: int = 0,
    motion: str = "boil",
    boil_frames: int = 1,
    anchor_frames: int = 8,
    flow_guide: str = "w",
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Grain`."""
    return Grain(strength, scale_px, seed, motion, boil_frames, anchor_frames, flow_guide)(w, ctx)
