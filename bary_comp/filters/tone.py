"""Tone curves of W: levels, gamma, contrast, posterize, ramp, invert, clamp.

``levels``, ``gamma``, ``contrast``, ``posterize`` and ``ramp`` are perceptual and work on
display-encoded values (W is sRGB-encoded first in the linear blend space, decoded after).
``invert`` and ``clamp`` work on W as the blend uses it (the blend space), so that ``invert``
swaps T0 and T1 exactly and ``clamp`` bounds the weights themselves. All are per pixel and
per channel: NaN stays NaN in its own pixel.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from bary_comp.rowwise import rowwise

from . import colour
from .base import FrameContext
from .params import ParamFilter, param

_DISPLAY = "display-encoded (sRGB) values"
_BLEND = "the blend space as it is (linear or display)"


def _spow(x: np.ndarray, p: float) -> np.ndarray:
    """Sign-preserving power, defined for negative values; row by row at one vector phase
    (``bary_comp.rowwise``), so that a pixel's power does not depend on the band it is in."""
    e = np.float32(p)
    return rowwise(lambda v: np.copysign(np.abs(v) ** e, v), np.asarray(x, dtype=np.float32))


@dataclass(frozen=True)
class Levels(ParamFilter):
    """Photoshop-style input/output levels with a midtone gamma.

    ``out_black + ((v - in_black) / (in_white - in_black)) ** (1/gamma) * (out_white - out_black)``.
    Colour space: display-encoded values. Values outside the input range are extrapolated (no
    clipping; the power is sign-preserving). ``gamma > 1`` brightens the midtones.
    Identity: the defaults (0, 1, 1, 0, 1).
    """

    name: ClassVar[str] = "levels"
    pointwise: ClassVar[bool] = True
    colour_space: ClassVar[str] = _DISPLAY
    identity: ClassVar[str] = "in_black=0:in_white=1:gamma=1:out_black=0:out_white=1 (the defaults)"

    in_black: float = param(0.0, "input value mapped to out_black", unit="value", range=(-1.0, 2.0))
    in_white: float = param(1.0, "input value mapped to out_white (> in_black)", unit="value", range=(-1.0, 2.0))
    gamma: float = param(1.0, "midtone gamma (> 1 brightens)", unit="exponent", range=(0.05, 20.0))
    out_black: float = param(0.0, "output value of in_black", unit="value", range=(-1.0, 2.0))
    out_white: float = param(1.0, "output value of in_white", unit="value", range=(-1.0, 2.0))

    def _check(self) -> None:
        if not self.in_white - self.in_black >= 1e-4:
            raise self._fail("in_white", f"must exceed in_black={self.in_black!r} by at least 1e-4")

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if (self.in_black, self.in_white, self.gamma, self.out_black, self.out_white) == (0, 1, 1, 0, 1):
            return w.copy()
        d = colour.to_display(w, ctx)
        x = (d - np.float32(self.in_black)) / np.float32(self.in_white - self.in_black)
        if self.gamma != 1.0:
            x = _spow(x, 1.0 / self.gamma)
        y = np.float32(self.out_black) + x * np.float32(self.out_white - self.out_black)
        return colour.from_display(y.astype(np.float32), ctx)


@dataclass(frozen=True)
class Gamma(ParamFilter):
    """Gamma curve v ** (1/gamma) (sign-preserving; gamma > 1 brightens).

    Colour space: display-encoded values. Identity: ``gamma=1``.
    """

    name: ClassVar[str] = "gamma"
    pointwise: ClassVar[bool] = True
    colour_space: ClassVar[str] = _DISPLAY
    identity: ClassVar[str] = "gamma=1"

    gamma: float = param(1.0, "exponent is 1/gamma (> 1 brightens)", unit="exponent", range=(0.05, 20.0))

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.gamma == 1.0:
            return w.copy()
        return colour.from_display(_spow(colour.to_display(w, ctx), 1.0 / self.gamma), ctx)


@dataclass(frozen=True)
class Contrast(ParamFilter):
    """Linear contrast about a pivot: pivot + (v - pivot) * factor.

    Colour space: display-encoded values (pivot 0.5 is display mid-grey). No clipping.
    Identity: ``factor=1``.
    """

    name: ClassVar[str] = "contrast"
    pointwise: ClassVar[bool] = True
    colour_space: ClassVar[str] = _DISPLAY
    identity: ClassVar[str] = "factor=1"

    factor: float = param(1.0, "contrast multiplier (0 = flat at pivot)", unit="x", range=(0.0, 10.0))
    pivot: float = param(0.5, "value left unchanged", unit="value", range=(0.0, 1.0))

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.factor == 1.0:
            return w.copy()
        p = np.float32(self.pivot)
        d = colour.to_display(w, ctx)
        return colour.from_display(p + (d - p) * np.float32(self.factor), ctx)


@dataclass(frozen=True)
class Posterize(ParamFilter):
    """Cel-look posterisation to ``bands`` levels with soft steps.

    With ``n = bands - 1``, ``u = v * n``, ``k = floor(u)`` and ``f = u - k``, the output is
    ``(k + ramp(f)) / n`` where ``ramp`` goes linearly from 0 to 1 over the central
    ``softness`` part of each band: ``softness=0`` rounds to the nearest of the ``bands`` levels
    ``0, 1/n, .., 1``; ``softness=1`` is the identity. Colour space: display-encoded values.
    Values outside [0, 1] continue the staircase.
    """

    name: ClassVar[str] = "posterize"
    pointwise: ClassVar[bool] = True
    colour_space: ClassVar[str] = _DISPLAY
    identity: ClassVar[str] = "softness=1"

    bands: int = param(4, "number of output levels", unit="levels", range=(2, 256))
    softness: float = param(
        0.0, "width of the transition between bands (1 = no posterisation)", unit="band", range=(0.0, 1.0)
    )

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.softness == 1.0:
            return w.copy()
        n = np.float32(self.bands - 1)
        u = colour.to_display(w, ctx) * n
        k = np.floor(u)
        f = u - k
        s = np.float32(self.softness)
        t = np.clip((f - np.float32(0.5) + s / 2) / s, 0, 1) if s > 0 else (f >= 0.5).astype(np.float32)
        return colour.from_display(((k + t) / n).astype(np.float32), ctx)


@dataclass(frozen=True)
class Ramp(ParamFilter):
    """Piecewise-linear colour ramp (like Blender's Color Ramp, linear interpolation).

    Each input value at ``stops[i]`` maps to ``values[i]``, linearly in between; values
    before the first stop or after the last hold the end values (as in Blender). Stops are in
    [0, 1] and non-decreasing (two equal stops make a hard step). Written
    ``ramp=stops=0.0/0.5/1.0:values=0.0/0.8/1.0``. Colour space: display-encoded values,
    per channel. Identity: ``stops=0/1:values=0/1`` (the default) on [0, 1].
    """

    name: ClassVar[str] = "ramp"
    pointwise: ClassVar[bool] = True
    colour_space: ClassVar[str] = _DISPLAY
    identity: ClassVar[str] = "stops=0.0/1.0:values=0.0/1.0 (the default), for W in [0, 1]"

    stops: tuple[float, ...] = param(
        (0.0, 1.0), "input positions, non-decreasing", unit="value", range=(0.0, 1.0), length=(2, 32)
    )
    values: tuple[float, ...] = param(
        (0.0, 1.0), "output value at each stop", unit="value", range=(-1.0, 2.0), length=(2, 32)
    )

    def _check(self) -> None:
        if len(self.values) != len(self.stops):
            raise self._fail("values", f"needs one value per stop ({len(self.stops)} stops)")
        if any(b < a for a, b in zip(self.stops, self.stops[1:])):
            raise self._fail("stops", "stops must be non-decreasing")

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        d = colour.to_display(w, ctx)
        y = np.interp(d, self.stops, self.values).astype(np.float32)
        if np.isnan(d).any():  # np.interp maps NaN to the last value: keep NaN
            y = np.where(np.isnan(d), d, y)
        return colour.from_display(y, ctx)


@dataclass(frozen=True)
class Invert(ParamFilter):
    """1 - W in the blend space: swaps the roles of T0 and T1 exactly.

    Colour space: the blend space as it is. Identity: applying it twice.
    """

    name: ClassVar[str] = "invert"
    pointwise: ClassVar[bool] = True
    colour_space: ClassVar[str] = _BLEND
    identity: ClassVar[str] = "invert,invert"

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        colour.is_display(ctx)  # validate the context like every filter
        return np.float32(1.0) - w


@dataclass(frozen=True)
class Clamp(ParamFilter):
    """Clamp W to [lo, hi] in the blend space (NaN stays NaN).

    Colour space: the blend space as it is. Identity: any ``lo <= min(W)`` and ``hi >= max(W)``
    (e.g. ``lo=-10:hi=10``).
    """

    name: ClassVar[str] = "clamp"
    pointwise: ClassVar[bool] = True
    colour_space: ClassVar[str] = _BLEND
    identity: ClassVar[str] = "lo <= min(W) and hi >= max(W), e.g. lo=-10:hi=10"

    lo: float = param(0.0, "lower bound", unit="value", range=(-10.0, 10.0))
    hi: float = param(1.0, "upper bound (>= lo)", unit="value", range=(-10.0, 10.0))

    def _check(self) -> None:
        if self.hi < self.lo:
            raise self._fail("hi", f"must be >= lo={self.lo!r}")

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        colour.is_display(ctx)
        return np.clip(w, np.float32(self.lo), np.float32(self.hi))


def levels(
    w: np.ndarray,
    in_black: float = 0.0,
    in_white: float = 1.0,
    gamma: float = 1.0,
    out_black: float = 0.0,
    out_white: float = 1.0,
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Levels`."""
    return Levels(in_black, in_white, gamma, out_black, out_white)(w, ctx)


def gamma(w: np.ndarray, gamma: float = 1.0, *, ctx: FrameContext | None = None) -> np.ndarray:
    """Function form of :class:`Gamma`."""
    return Gamma(gamma)(w, ctx)


def contrast(w: np.ndarray, factor: float = 1.0, pivot: float = 0.5, *, ctx: FrameContext | None = None) -> np.ndarray:
    """Function form of :class:`Contrast`."""
    return Contrast(factor, pivot)(w, ctx)


def posterize(w: np.ndarray, bands: int = 4, softness: float = 0.0, *, ctx: FrameContext | None = None) -> np.ndarray:
    """Function form of :class:`Posterize`."""
    return Posterize(bands, softness)(w, ctx)


def ramp(
    w: np.ndarray,
    stops: tuple[float, ...] = (0.0, 1.0),
    values: tuple[float, ...] = (0.0, 1.0),
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Ramp`."""
    return Ramp(tuple(stops), tuple(values))(w, ctx)


def invert(w: np.ndarray, *, ctx: FrameContext | None = None) -> np.ndarray:
    """Function form of :class:`Invert`."""
    return Invert()(w, ctx)


def clamp(w: np.ndarray, lo: float = 0.0, hi: float = 1.0, *, ctx: FrameContext | None = None) -> np.ndarray:
    """Function form of :class:`Clamp`."""
    return Clamp(lo, hi)(w, ctx)
