"""Dithering of W: ordered (Bayer, blue noise), random and error diffusion."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.lib.stride_tricks import as_strided

from . import colour
from ._flow import sample_along
from ._motion import (
    anchor_param,
    boil_param,
    flow_guide_param,
    motion_footprint,
    motion_param,
    motion_radius,
    pattern_time,
)
from ._random import frame_rng, uniform_rows
from .base import Footprint, FrameContext, whole_frame
from .bluenoise import blue_noise_mask
from .params import ParamFilter, param

#: Error-diffusion kernels: (dy, dx, weight); raster order, left to right.
KERNELS = {
    "floyd-steinberg": ((0, 1, 7 / 16), (1, -1, 3 / 16), (1, 0, 5 / 16), (1, 1, 1 / 16)),
    "atkinson": ((0, 1, 1 / 8), (0, 2, 1 / 8), (1, -1, 1 / 8), (1, 0, 1 / 8), (1, 1, 1 / 8), (2, 0, 1 / 8)),
}


def bayer_matrix(order: int = 3) -> np.ndarray:
    """``2**order`` square Bayer index matrix (0 .. 4**order - 1)."""
    m = np.zeros((1, 1), dtype=np.int64)
    for _ in range(order):
        m = np.block([[4 * m, 4 * m + 2], [4 * m + 3, 4 * m + 1]])
    return m


def _tile(mask: np.ndarray, h: int, w: int) -> np.ndarray:
    reps = (-(-h // mask.shape[0]), -(-w // mask.shape[1]))
    return np.tile(mask, reps)[:h, :w]


def _skewed(a: np.ndarray, h: int, w: int) -> np.ndarray:
    """The ``h x w x c`` image view of a skewed ``(w + 2h + .., h + .., c)`` buffer.

    Pixel (y, x) lives at ``a[x + 2*y, y]``: one wavefront ``x + 2*y = t`` is then the
    contiguous run ``a[t, y0:y1]``.
    """
    s_t, s_y, s_c = a.strides
    return as_strided(a, shape=(h, w, a.shape[2]), strides=(2 * s_t + s_y, s_t, s_c), writeable=True)


def error_diffuse(v: np.ndarray, levels: int, kernel) -> np.ndarray:
    """Error diffusion of ``v`` (``H x W x C`` in [0, 1]) to ``levels`` levels.

    The same result as the raster-order loop (left to right, top to bottom), computed one
    wavefront at a time: with the kernels here, pixel (y, x) only depends on pixels with a
    smaller ``t = x + 2*y``. The image is stored skewed (pixel (y, x) at ``[t, y]``), so each
    wavefront is one contiguous slice, and so is each of its error targets (``dx + 2*dy``
    rows down, ``dy`` columns over): every step is a dozen vectorised operations, about
    ``W + 2H`` steps a frame. Errors leaving the image land in unused cells and are dropped.
    """
    h, w, c = v.shape
    buf = np.zeros((w + 2 * h + 4, h + 2, c), dtype=np.float32)
    _skewed(buf, h, w)[...] = v
    out = np.zeros_like(buf)
    n = np.float32(levels - 1)
    taps = [(dx + 2 * dy, dy, np.float32(wt)) for dy, dx, wt in kernel]
    for t in range(w + 2 * (h - 1)):
        y0 = max(0, (t - w + 2) // 2)
        y1 = min(h - 1, t // 2) + 1
        vals = buf[t, y0:y1]
        q = np.rint(vals * n)
        np.clip(q, 0, n, out=q)
        q /= n
        out[t, y0:y1] = q
        err = vals - q
        for dt, dy, wt in taps:
            buf[t + dt, y0 + dy : y1 + dy] += err * wt
    return np.ascontiguousarray(_skewed(out, h, w))


def _exact_cell_mean(v: np.ndarray, d: int) -> np.ndarray:
    h, w = v.shape[:2]
    ys, xs = np.arange(0, h, d), np.arange(0, w, d)
    s = np.add.reduceat(np.add.reduceat(v, ys, axis=0, dtype=np.float64), xs, axis=1)
    cy = np.diff(np.append(ys, h)).astype(np.float64)
    cx = np.diff(np.append(xs, w)).astype(np.float64)
    return (s / (cy[:, None, None] * cx[None, :, None])).astype(np.float32)


def cell_mean(v: np.ndarray, d: int) -> np.ndarray:
    """Means of ``d x d`` cells (partial cells at the right/bottom edges average what they hold).

    Whole cells go through OpenCV's area resize (an exact box mean for an integer factor, forty
    times faster than numpy's reduceat); the partial edge cells, a thin strip, through numpy.
    """
    import cv2

    h, w, c = v.shape
    full_h, full_w = h // d, w // d
    out = np.empty((-(-h // d), -(-w // d), c), np.float32)
    if full_h and full_w:
        inner = cv2.resize(v[: full_h * d, : full_w * d], (full_w, full_h), interpolation=cv2.INTER_AREA)
        out[:full_h, :full_w] = inner.reshape(full_h, full_w, c)
    if full_w * d < w:
        out[:full_h, full_w:] = _exact_cell_mean(v[: full_h * d, full_w * d :], d)
    if full_h * d < h:
        out[full_h:] = _exact_cell_mean(v[full_h * d :], d)
    return out


def cell_repeat(g: np.ndarray, d: int, h: int, w: int) -> np.ndarray:
    """Each cell value repeated over its ``d x d`` cell, cropped to ``h x w``."""
    import cv2

    gh, gw, c = g.shape
    # The "exact" nearest-neighbour mode replicates integer factors exactly (plain NEAREST
    # misplaces a column at some factors, 49 among them).
    big = cv2.resize(g, (gw * d, gh * d), interpolation=cv2.INTER_NEAREST_EXACT).reshape(gh * d, gw * d, c)
    return np.ascontiguousarray(big[:h, :w])


@dataclass(frozen=True)
class Dither(ParamFilter):
    """Quantise W to ``levels`` levels per channel with a dither pattern.

    Colour space: display-encoded values (W is sRGB-encoded first in the linear blend space and
    decoded after), clipped to [0, 1]; the output holds only the values ``k / (levels - 1)`` in
    display encoding and keeps the local mean. ``dot_px > 1`` dithers the means of
    ``dot_px x dot_px`` cells and repeats each result over its cell (larger dots).
    ``mode=rgb`` dithers each channel (coloured dots; blue-noise and random use a different
    pattern per channel); ``mode=luma`` dithers the Rec.709 luma and writes it to every channel
    (grey dots).

    Methods: ``bayer`` (8x8 ordered), ``blue-noise`` (64x64 void-and-cluster mask, shifted per
    frame and channel), ``random`` (white-noise thresholds), ``floyd-steinberg`` and ``atkinson``
    (error diffusion; Atkinson spreads 6/8 of the error, so it loses some mean in
    near-black/near-white areas by design). The ordered methods output
    ``floor(v * (levels - 1) + t) / (levels - 1)`` for a threshold ``t`` in [0, 1): Bayer
    ``(index + 0.5) / 64``, random ``rng.random((cells_y, cells_x, C), float32)``, blue noise
    the mask value. ``random`` and ``blue-noise`` draw from
    ``np.random.default_rng([seed, ctx.frame])`` only; the others do not depend on seed/frame
    (a static pattern).

    Motion (see filters._motion) of the threshold methods: ``boil`` with ``boil_frames=1``
    (default) draws the random and blue-noise thresholds of each frame, as above, and
    ``boil_frames=N`` those of ``f - f mod N``; ``fixed`` those of frame 0; ``flow`` carries the
    fixed thresholds from the anchor frame along the optical flow of W (nearest sample, so the thresholds
    keep their distribution) and compares each pixel (not cell means) with them, so the dots move
    with the objects. Bayer thresholds do not depend on the frame; error diffusion draws no
    pattern, so motion does not change it.

    Identity: none that is exact; ``levels=256`` only rounds to 8 bits. NaN pixels stay NaN;
    +/-Inf are clipped to the top/bottom level.
    """

    name: ClassVar[str] = "dither"
    colour_space: ClassVar[str] = "display-encoded (sRGB) values"
    identity: ClassVar[str] = "none exact (levels=256 rounds to 8 bits)"

    method: str = param(
        "bayer", "dither pattern", choices=("bayer", "floyd-steinberg", "atkinson", "blue-noise", "random")
    )
    levels: int = param(2, "output levels per channel", unit="levels", range=(2, 256))
    dot_px: int = param(1, "dot (cell) size", unit="px", range=(1, 64))
    mode: str = param("rgb", "dither each channel or the luma", choices=("rgb", "luma"))
    seed: int = param(0, "random seed (random, blue-noise)", range=(0, 2**32 - 1))
    motion: str = motion_param("boil")
    boil_frames: int = boil_param()
    anchor_frames: int = anchor_param()
    flow_guide: str = flow_guide_param()

    @property
    def radius_frames(self) -> int:
        return 0 if self.method in KERNELS else motion_radius(self)

    def footprint(self, height: int, width: int) -> Footprint:
        """Error diffusion: whole-frame (sequential). Threshold methods: bit-identical with a
        halo of ``dot_px - 1`` rows (the cells a band touches are whole in it), the pattern laid
        by absolute frame row; ``motion=flow``: whole-frame."""
        if self.method in KERNELS:
            return whole_frame(
                self.name,
                f"{self.method} error diffusion is sequential: each pixel "
                "depends on every pixel before it in raster order",
            )
        return motion_footprint(self, rows=self.dot_px - 1)

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        h, wd, c = w.shape
        row0, height = ctx.rows_of(h)
        d = colour.to_display(w, ctx)
        nan = np.isnan(d)
        has_nan = bool(nan.any())
        v = np.clip(d, 0.0, 1.0)  # +/-Inf go to the end levels; NaN is dealt with below
        if has_nan:
            v[nan] = 0.0
        luma = self.mode == "luma" and c == 3
        if luma:
            v = colour.luma(v)[:, :, None]
        frame, flow = (0, None) if self.method in KERNELS else pattern_time(self, w, ctx)
        # Cells are laid from the frame's top row: a band that starts inside a cell holds its
        # rows above the next cell boundary as a partial cell of their own (halo rows).
        parts = self._cell_parts(row0, h)
        if flow is not None:
            q = self._carried(np.ascontiguousarray(v, dtype=np.float32), frame, flow)
        else:
            g = np.concatenate([cell_mean(v[a:b], self.dot_px) for a, b in parts]) if self.dot_px > 1 else v
            cells = -(-height // self.dot_px)
            q = self._quantise(np.ascontiguousarray(g, dtype=np.float32), frame, row0 // self.dot_px, cells)
        if not colour.is_display(ctx):
            # Only `levels` values occur: decode them once and look them up.
            n = self.levels - 1
            lut = colour.srgb_decode(np.arange(n + 1, dtype=np.float32) / np.float32(n))
            q = lut[np.rint(q * np.float32(n)).astype(np.intp)]
        if self.dot_px > 1 and flow is None:
            if len(parts) == 1:
                q = cell_repeat(q, self.dot_px, h, wd)
            else:
                (a, b), (_, e) = parts
                q = np.concatenate(
                    [cell_repeat(q[:1], self.dot_px, b - a, wd), cell_repeat(q[1:], self.dot_px, e - b, wd)]
                )
        out = np.repeat(q, 3, axis=2) if luma else q
        if has_nan:
            out = np.where(nan, np.float32(np.nan), out)
        return out

    def _cell_parts(self, row0: int, h: int) -> list[tuple[int, int]]:
        """Row spans of a band that hold whole rows of cells: one, or a partial cell above one."""
        lead = min((-row0) % self.dot_px, h)
        return [(0, h)] if lead in (0, h) else [(0, lead), (lead, h)]

    def _carried(self, v: np.ndarray, frame: int, flow: np.ndarray) -> np.ndarray:
        """Pixels quantised with the cell thresholds of ``frame`` sampled along ``flow``."""
        h, wd, c = v.shape
        d = self.dot_px
        thr = self._thresholds(-(-h // d), -(-wd // d), c, frame)
        if d > 1:
            thr = cell_repeat(np.ascontiguousarray(thr), d, h, wd)
        thr = sample_along(np.broadcast_to(thr, (h, wd, thr.shape[2])), flow, nearest=True)
        return self._threshold(v, thr)

    def _thresholds(self, gh: int, gw: int, c: int, frame: int, cy0: int = 0, cells: int = 0) -> np.ndarray:
        """Thresholds of the cell rows ``[cy0, cy0 + gh)`` of a frame ``cells`` cell rows high
        (0: ``gh``)."""
        if self.method == "bayer":
            t = ((bayer_matrix(3) + 0.5) / 64.0).astype(np.float32)
            return _tile(np.roll(t, -cy0, axis=0), gh, gw)[:, :, None]
        if self.method == "random":
            return uniform_rows(self.seed, frame, (cells or gh, gw, c), cy0, gh)

        mask = blue_noise_mask(64)
        shifts = frame_rng(self.seed, frame).integers(0, 64, size=(c, 2))
        return np.stack(
            [_tile(np.roll(mask, (int(s[0]) - cy0, int(s[1])), axis=(0, 1)), gh, gw) for s in shifts], axis=2
        )

    def _threshold(self, g: np.ndarray, thr: np.ndarray) -> np.ndarray:
        n = self.levels - 1
        q = g * np.float32(n)
        q += thr
        np.floor(q, out=q)
        np.clip(q, 0, n, out=q)
        q *= np.float32(1.0 / n)
        return q

    def _quantise(self, g: np.ndarray, frame: int, cy0: int, cells: int) -> np.ndarray:
        gh, gw, c = g.shape
        if self.method in KERNELS:
            return error_diffuse(g, self.levels, KERNELS[self.method])
        return self._threshold(g, self._thresholds(gh, gw, c, frame, cy0, cells))


def dither(
    w: np.ndarray,
    method: str = "bayer",
    levels: int = 2,
    dot_px: int = 1,
    mode: str = "rgb",
    seed: int = 0,
    motion: str = "boil",
    boil_frames: int = 1,
    anchor_frames: int = 8,
    flow_guide: str = "w",
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Dither`."""
    return Dither(method, levels, dot_px, mode, seed, motion, boil_frames, anchor_frames, flow_guide)(w, ctx)
