"""Paper or canvas texture modulating W: procedural (fibres and cloud) or a scanned image."""

from __future__ import annotations

import math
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
from ._texture import fitted_texture
from .base import FrameContext
from .errors import FilterError
from .params import param

#: Fibre directions of the procedural paper (degrees): four, so no direction dominates.
FIBRE_ANGLES_DEG = (0.0, 45.0, 90.0, 135.0)


@lru_cache(maxsize=16)
def _line_kernel(length_px: int, angle_deg: float) -> np.ndarray:
    """A normalised anti-aliased line of ``length_px`` pixels through the kernel's centre."""
    import cv2

    k = np.zeros((length_px, length_px), np.float32)
    c = (length_px - 1) / 2.0
    dx, dy = math.cos(math.radians(angle_deg)) * c, math.sin(math.radians(angle_deg)) * c
    shift = 4  # sub-pixel end points, 1/16 px
    p0 = (int(round((c - dx) * 16)), int(round((c - dy) * 16)))
    p1 = (int(round((c + dx) * 16)), int(round((c + dy) * 16)))
    cv2.line(k, p0, p1, 1.0, 1, cv2.LINE_AA, shift)
    k /= k.sum()
    k.flags.writeable = False
    return k


def _unit(x: np.ndarray) -> np.ndarray:
    x -= np.float32(x.mean(dtype=np.float64))
    std = float(x.std(dtype=np.float64))
    return x / np.float32(std) if std > 1e-12 else x


@lru_cache(maxsize=2)
def paper_texture(h: int, w: int, scale_px: float, fibres: float, seed: int, frame: int) -> np.ndarray:
    """Zero-mean, unit-std ``h x w`` procedural paper (float32, read-only), deterministic per
    (seed, frame); the last two are kept, so a fixed paper is made once per run.

    From ``np.random.default_rng([seed, frame])``: a cloud (``standard_normal`` float32 ``h x w``
    Gaussian-blurred with sigma ``4 * scale_px``) and fibres (for each of four directions,
    0/45/90/135 degrees, sparse noise, ``standard_normal`` cubed, smeared along a line of
    ``6 * scale_px`` px), each normalised, mixed ``(1 - fibres) : fibres``, normalised again.
    """
    import cv2

    rng = frame_rng(seed, frame)
    s = 4.0 * scale_px
    cloud = _unit(
        cv2.GaussianBlur(
            rng.standard_normal((h, w), dtype=np.float32), (0, 0), s, sigmaY=s, borderType=cv2.BORDER_REFLECT
        )
    )
    length = max(3, 2 * int(round(3.0 * scale_px)) + 1)
    fib = np.zeros((h, w), np.float32)
    for angle in FIBRE_ANGLES_DEG:
        n = rng.standard_normal((h, w), dtype=np.float32)
        n *= n * n  # heavy tails: a few strong fibres, not a uniform hatch
        fib += cv2.filter2D(n, -1, _line_kernel(length, angle), borderType=cv2.BORDER_REFLECT)
    mix = _unit(np.float32(1.0 - fibres) * cloud + np.float32(fibres) * _unit(fib))
    mix.flags.writeable = False
    return mix


@dataclass(frozen=True)
class Paper(ModulatingPattern):
    """Modulate W with a paper or canvas texture: ``v * (1 + strength * p)``.

    ``p`` is a zero-mean, unit-std texture, the same on every channel: procedural paper (see
    :func:`paper_texture`; ``scale_px`` the fibre width, ``fibres`` the share of fibres against
    cloud) or, when ``texture`` names an image file, its Rec.709 luma (of the stored values),
    normalised the same way. ``fit=tile`` repeats the image from the top-left corner (it must be
    at least 16 x 16 px and no larger than the frame); ``fit=scale`` resizes it to the frame (it
    must have the frame's aspect ratio within 1%). An unreadable image or one that does not fit
    is an error before frame one, naming the file. A relative path is taken from the current
    directory of each process (on a Dask cluster give a path on the shared storage that every
    worker sees alike).

    Motion (see filters._motion): ``fixed`` (default) keeps the paper on the screen, ``boil``
    redraws it every ``boil_frames`` frames (a scanned texture is shifted by a random whole
    number of pixels instead), ``flow`` carries it with the optical flow of W.

    Colour space: display-encoded values (multiplicative, so W = 0 stays 0; values may leave
    [0, 1], the pipeline clamps). Identity: ``strength=0``. Per-pixel given the texture: NaN
    stays in its own pixel.
    """

    name: ClassVar[str] = "paper"
    colour_space: ClassVar[str] = "display-encoded (sRGB) values"
    identity: ClassVar[str] = "strength=0"

    strength: float = param(0.25, "relative modulation (standard deviation)", unit="x", range=(0.0, 1.0))
    scale_px: float = param(2.0, "procedural fibre width", unit="px", range=(0.5, 32.0))
    fibres: float = param(0.6, "procedural share of fibres against cloud", unit="fraction", range=(0.0, 1.0))
    texture: str = param("", "texture image file (empty: procedural paper)", path=True)
    fit: str = param("tile", "how a texture image covers the frame", choices=("tile", "scale"))
    seed: int = param(0, "random seed", range=(0, 2**32 - 1))
    motion: str = motion_param("fixed")
    boil_frames: int = boil_param()
    anchor_frames: int = anchor_param()
    flow_guide: str = flow_guide_param()

    def preflight(self, width: int, height: int) -> None:
        if self.texture:
            self._scan(width, height)

    def _scan(self, width: int, height: int) -> np.ndarray:
        try:
            return fitted_texture(self.texture, self.fit, width, height)
        except FilterError as exc:
            raise FilterError(f"{self.name}: {exc}") from None

    def _pattern(self, h: int, w: int, frame: int) -> np.ndarray:
        if not self.texture:
            return paper_texture(h, w, self.scale_px, self.fibres, self.seed, frame)
        t = self._scan(w, h)
        if self.motion != "boil":
            return t
        dy, dx = (int(v) for v in frame_rng(self.seed, frame).integers(0, (h, w)))
        return np.roll(t, (dy, dx), axis=(0, 1))

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.strength == 0.0:
            return w.copy()
        p = pattern_rows(self, w, ctx, self._pattern)
        mod = np.float32(1.0) + np.float32(self.strength) * p
        return colour.from_display(colour.to_display(w, ctx) * mod[:, :, None], ctx)


def paper(
    w: np.ndarray,
    strength: float = 0.25,
    scale_px: float = 2.0,
    fibres: float = 0.6,
    texture: str = "",
    fit: str = "tile",
    seed: int = 0,
    motion: str = "fixed",
    boil_frames: int = 1,
    anchor_frames: int = 8,
    flow_guide: str = "w",
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Paper`."""
    return Paper(strength, scale_px, fibres, texture, fit, seed, motion, boil_frames, anchor_frames, flow_guide)(w, ctx)
