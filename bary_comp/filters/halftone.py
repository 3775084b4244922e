"""Halftone screens of W: round, square or line dots on a rotated grid, one screen per channel."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar

import numpy as np

from bary_comp.rowwise import rowwise

from . import colour
from ._flow import pixel_grid
from ._motion import (
    anchor_param,
    boil_param,
    flow_guide_param,
    motion_footprint,
    motion_param,
    motion_radius,
    pattern_time,
)
from ._random import frame_rng
from .base import Footprint, FrameContext
from .params import ParamFilter, param

SHAPES = ("round", "square", "line")


def _disc_in_cell(r: np.ndarray) -> np.ndarray:
    """Area of the disc of radius ``r`` (cell units) inside the unit cell centred on it, row by
    row at one vector phase (``bary_comp.rowwise``: the arccos of a pixel must not depend on
    the band's rows)."""
    return rowwise(_disc_area, np.asarray(r, dtype=np.float32))


def _disc_area(r: np.ndarray) -> np.ndarray:
    inside = np.float32(np.pi) * r * r
    rr = np.maximum(r, np.float32(0.5))
    corner = inside - 4 * (rr * rr * np.arccos(np.float32(0.5) / rr) - np.float32(0.5) * np.sqrt(rr * rr - 0.25))
    return np.where(r <= 0.5, inside, corner)


@lru_cache(maxsize=3)
def _screen_on_grid(
    h: int, w: int, period_px: float, angle_deg: float, shape: str, phase: tuple[float, float], row0: int = 0
) -> np.ndarray:
    """:func:`screen_threshold` on the pixel grid of the rows ``[row0, row0 + h)`` (read-only; a
    fixed screen is made once)."""
    t = screen_threshold(*pixel_grid(h, w, row0), period_px=period_px, angle_deg=angle_deg, shape=shape, phase=phase)
    t.flags.writeable = False
    return t


def screen_threshold(
    x: np.ndarray, y: np.ndarray, *, period_px: float, angle_deg: float, shape: str, phase: tuple[float, float]
) -> np.ndarray:
    """Threshold ``t`` in [0, 1] of a halftone screen at pixel positions ``(x, y)``.

    The screen's cells are ``period_px`` squares rotated by ``angle_deg`` (clockwise as seen on
    screen: the u axis points along ``(cos a, sin a)`` with y down), shifted by ``phase`` cells:
    ``u = (x cos a + y sin a) / period + phase[0]``, ``v = (-x sin a + y cos a) / period +
    phase[1]``; ``(fu, fv)`` is the position in the cell,
    from its centre, in [-0.5, 0.5). ``t`` is the fraction of the cell covered by the dot that
    just reaches this pixel, so a dot of value ``v`` (covering ``t < v``) covers ``v`` of the cell:
    round: the disc of radius ``hypot(fu, fv)`` clipped to the cell; square: ``4 max(|fu|, |fv|)^2``;
    line: ``2 |fv|`` (lines along u).
    """
    a = math.radians(angle_deg)
    ca, sa = np.float32(math.cos(a) / period_px), np.float32(math.sin(a) / period_px)
    u = x * ca + y * sa + np.float32(phase[0])
    v = y * ca - x * sa + np.float32(phase[1])
    fu = u - np.floor(u) - np.float32(0.5)
    fv = v - np.floor(v) - np.float32(0.5)
    if shape == "line":
        return 2 * np.abs(fv)
    if shape == "square":
        m = np.maximum(np.abs(fu), np.abs(fv))
        return 4 * m * m
    return _disc_in_cell(np.sqrt(fu * fu + fv * fv))


@dataclass(frozen=True)
class Halftone(ParamFilter):
    """Print W as a halftone: dots on a rotated screen whose size follows W.

    Colour space: display-encoded (sRGB) values, clipped to [0, 1]: a pixel is 1 where the
    screen's threshold (see :func:`screen_threshold`) is below the value, else 0, so each cell of
    a flat area is covered by the fraction of the cell that its value says. ``dots_per_100px``
    cells per 100 pixels along each screen axis. ``mode=rgb`` screens channel ``c`` at
    ``angles_deg[c]`` (CMY style; the default 15/75/0 degrees are the classic cyan, magenta,
    yellow angles; one angle screens every channel alike); ``mode=luma`` screens the Rec.709 luma
    at ``angles_deg[0]`` and writes it to every channel. The screens share one phase (in cells),
    ``np.random.default_rng([seed, pattern frame]).random(2)``, the
    pattern frame following ``motion`` (fixed: frame 0; boil: redrawn every ``boil_frames``;
    flow: frame 0's screen positions are carried along the optical flow of W, see filters._motion,
    and looked up exactly, without resampling).

    Identity: none (the output holds only 0 and 1). NaN pixels stay NaN; +/-Inf give 1/0.
    """

    name: ClassVar[str] = "halftone"
    colour_space: ClassVar[str] = "display-encoded (sRGB) values"
    identity: ClassVar[str] = "none (the output holds only 0 and 1)"

    shape: str = param("round", "dot shape", choices=SHAPES)
    dots_per_100px: float = param(12.0, "screen frequency: cells per 100 px", unit="dots/100px", range=(0.5, 50.0))
    angles_deg: tuple = param(
        (15.0, 75.0, 0.0),
        "screen angle per channel (one value: all alike)",
        unit="deg",
        range=(-360.0, 360.0),
        length=(1, 3),
    )
    mode: str = param("rgb", "one screen per channel, or the luma", choices=("rgb", "luma"))
    seed: int = param(0, "random seed (screen phase)", range=(0, 2**32 - 1))
    motion: str = motion_param("fixed")
    boil_frames: int = boil_param()
    anchor_frames: int = anchor_param()
    flow_guide: str = flow_guide_param()

    @property
    def radius_frames(self) -> int:
        return motion_radius(self)

    def footprint(self, height: int, width: int) -> Footprint:
        """No halo: the screen is a function of the absolute pixel position, so a band is
        bit-identical; ``motion=flow``: whole-frame."""
        return motion_footprint(self)

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        h, wd, c = w.shape
        row0, _ = ctx.rows_of(h)
        d = colour.to_display(w, ctx)
        nan = np.isnan(d)
        v = np.clip(np.where(nan, np.float32(0), d), 0.0, 1.0)
        luma = self.mode == "luma" and c == 3
        if luma:
            v = colour.luma(v)[:, :, None]
        frame, flow = pattern_time(self, w, ctx)
        gx, gy = pixel_grid(h, wd, row0)
        if flow is not None:
            gx, gy = gx + flow[..., 0], gy + flow[..., 1]
        rnd = frame_rng(self.seed, frame).random(2)
        phase = (float(rnd[0]), float(rnd[1]))
        period = 100.0 / self.dots_per_100px
        out = np.empty(v.shape, np.float32)
        for k in range(v.shape[2]):
            angle = self.angles_deg[k % len(self.angles_deg)]
            if flow is None:
                t = _screen_on_grid(h, wd, period, angle, self.shape, phase, row0)
            else:
                t = screen_threshold(gx, gy, period_px=period, angle_deg=angle, shape=self.shape, phase=phase)
            vk = v[:, :, k]
            out[:, :, k] = (t < vk) | (vk >= 1.0)
        if luma:
            out = np.repeat(out, 3, axis=2)
        return np.where(nan, np.float32(np.nan), out)


def halftone(
    w: np.ndarray,
    shape: str = "round",
    dots_per_100px: float = 12.0,
    angles_deg: tuple = (15.0, 75.0, 0.0),
    mode: str = "rgb",
    seed: int = 0,
    motion: str = "fixed",
    boil_frames: int = 1,
    anchor_frames: int = 8,
    flow_guide: str = "w",
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Halftone`."""
    return Halftone(shape, dots_per_100px, angles_deg, mode, seed, motion, boil_frames, anchor_frames, flow_guide)(
        w, ctx
    )
