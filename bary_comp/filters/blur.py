"""Spatial blurs of W: Gaussian, box, median, bilateral and guided."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import ClassVar

import numpy as np

from . import colour
from ._neighbourhood import as3d, fill_nonfinite, nonfinite_mask, restore_nonfinite
from .base import Footprint, FrameContext, whole_frame
from .errors import FilterError
from .params import ParamFilter, param

#: Above this sigma the Gaussian is done in the DCT domain (same result, constant time).
_DCT_SIGMA = 10.0
#: The bilateral window radius is capped (its cost grows with the square of the radius).
_BILATERAL_MAX_RADIUS = 15


def box_width(sigma_px: float) -> int:
    """Odd box width whose variance ``(k^2 - 1) / 12`` is closest to ``sigma_px ** 2``."""
    return 2 * int(round((math.sqrt(12.0 * sigma_px * sigma_px + 1.0) - 1.0) / 2.0)) + 1


#: The band form of a Gaussian above _DCT_SIGMA truncates its kernel at this many sigmas.
_BAND_SIGMAS = 6.0

#: DCT coefficients whose Gaussian gain is below this are left out (far under float32 precision).
_DCT_GAIN_FLOOR = 1e-8


@lru_cache(maxsize=8)
def _dct_gaussian_basis(n: int, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """The orthonormal DCT-II rows of length ``n`` that a Gaussian of ``sigma`` keeps, and
    their gains. A large Gaussian keeps few frequencies (about ``2n / sigma``), so two small
    matrix products per axis do the work of two full transforms."""
    k = np.arange(n)
    gain = np.exp(-0.5 * (sigma * np.pi * k / n) ** 2)
    kept = max(1, int(np.count_nonzero(gain > _DCT_GAIN_FLOOR)))
    basis = np.sqrt(2.0 / n) * np.cos(np.pi * (k[None, :] + 0.5) * k[:kept, None] / n)
    basis[0] /= np.sqrt(2.0)
    return basis.astype(np.float32), gain[:kept, None].astype(np.float32)


def _gaussian_dct(x: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur with reflected borders, exactly, in the DCT-II domain (the DCT's even
    extension is the reflected border); only the frequencies the Gaussian keeps are computed."""
    h, w, c = x.shape
    rows, row_gain = _dct_gaussian_basis(h, float(sigma))
    cols, col_gain = _dct_gaussian_basis(w, float(sigma))
    ky = len(rows)
    a = rows @ x.reshape(h, w * c)  # ky x (w c): DCT down the columns
    a *= row_gain
    a = np.ascontiguousarray(a.reshape(ky, w, c).transpose(1, 0, 2)).reshape(w, ky * c)
    b = cols @ a  # kx x (ky c): DCT along the rows
    b *= col_gain
    a = cols.T @ b  # back along the rows
    a = np.ascontiguousarray(a.reshape(w, ky, c).transpose(1, 0, 2)).reshape(ky, w * c)
    return (rows.T @ a).reshape(h, w, c)


def band_radius_px(sigma: float) -> int:
    """Halo of the band form of a Gaussian above ``_DCT_SIGMA``: ``ceil(6 sigma)``, where the
    kernel's tails (2e-9 of its mass) are far under float32 rounding."""
    return int(math.ceil(_BAND_SIGMAS * sigma))


#: Rows (and columns) of output per matrix product of the band form: each product reads
#: ``2 r`` more, so small blocks waste fewer multiplications; below 64 BLAS slows down.
_BAND_BLOCK = 64
#: Columns per strip of the band form: a strip's passes hold the band's rows of these columns
#: (and ``r`` more each side), so the working set of a band is its rows x this, not x the width.
_BAND_STRIP_COLS = 2048


@lru_cache(maxsize=8)
def _band_taps(sigma: float) -> np.ndarray:
    """The sampled Gaussian of the band form, truncated at ``band_radius_px`` and normalised."""
    r = band_radius_px(sigma)
    t = np.arange(-r, r + 1, dtype=np.float64)
    g = np.exp(-0.5 * (t / sigma) ** 2)
    return (g / g.sum()).astype(np.float32)


@lru_cache(maxsize=16)
def _band_toeplitz(sigma: float, rows: int) -> np.ndarray:
    """``rows x (rows + 2 r)``: row ``i`` holds the taps from column ``i`` on."""
    g = _band_taps(sigma)
    out = np.zeros((rows, rows + len(g) - 1), np.float32)
    for i in range(rows):
        out[i, i : i + len(g)] = g
    return out


def _tap_rows(x: np.ndarray, r: int, i0: int, m: int, n: int, offset: int) -> np.ndarray:
    """The rows of ``x`` that outputs ``[i0, i0 + m)`` of a convolution of radius ``r`` down
    axis 0 read, on a line of ``n`` samples reflected at its ends (period ``2 n``: the DCT's
    even extension) of which ``x`` holds ``[offset, offset + len(x))``: a view inside, a
    copy where the taps reach past an end."""
    if i0 - r >= offset and i0 + m + r <= min(n, offset + len(x)):
        return x[i0 - r - offset : i0 + m + r - offset]
    i = np.arange(i0 - r, i0 + m + r) % (2 * n)
    return x[np.where(i >= n, 2 * n - 1 - i, i) - offset]


def _gaussian_band(x: np.ndarray, sigma: float, lo: int, hi: int) -> np.ndarray:
    """The band form of a Gaussian above ``_DCT_SIGMA``: the sampled kernel truncated at
    ``band_radius_px``, reflected borders (reflected again where the band is shorter than the
    kernel, as the DCT's even extension is). Only rows ``[lo, hi)`` are blurred, down the
    columns first, so the halo rows are read but never filtered along; the rows outside are
    ``x``'s own (a band's inner halo, which no kept row of the band depends on).

    Both passes are matrix products with the taps (OpenCV's pass of a long float kernel is
    several times slower than BLAS), over strips of ``_BAND_STRIP_COLS`` columns (read with
    ``r`` columns either side) and blocks of ``_BAND_BLOCK`` rows. The pass down the columns
    gives each block transposed, columns first, which is the layout the pass along the rows
    needs."""
    r = band_radius_px(sigma)
    h, w, c = x.shape
    out = np.empty_like(x)
    out[:lo], out[hi:] = x[:lo], x[hi:]
    for x0 in range(0, w, _BAND_STRIP_COLS):
        x1 = min(w, x0 + _BAND_STRIP_COLS)
        c0, c1 = max(0, x0 - r), min(w, x1 + r)  # the columns this strip reads
        strip = x[:, c0:c1].reshape(h, -1)
        along = np.empty((x1 - x0, c * _BAND_BLOCK), np.float32)
        for i0 in range(lo, hi, _BAND_BLOCK):
            m = min(_BAND_BLOCK, hi - i0)
            down = (_tap_rows(strip, r, i0, m, h, 0).T @ _band_toeplitz(float(sigma), m).T).reshape(c1 - c0, c * m)
            for j0 in range(x0, x1, _BAND_BLOCK):
                k = min(_BAND_BLOCK, x1 - j0)
                taps = _band_toeplitz(float(sigma), k)
                np.matmul(taps, _tap_rows(down, r, j0, k, w, c0), out=along[j0 - x0 : j0 - x0 + k, : c * m])
            out[i0 : i0 + m, x0:x1] = along[:, : c * m].reshape(x1 - x0, c, m).transpose(2, 0, 1)
    return out


def _linear_filter(
    kind: str, sigma: float, band: tuple[int, int] | None = None
) -> Callable[[np.ndarray], np.ndarray] | None:
    """The blur of ``kind``; ``band``: the rows ``[lo, hi)`` of a band that its footprint makes
    exact (the band form of a Gaussian above ``_DCT_SIGMA`` blurs only those)."""
    import cv2

    if kind == "box":
        k = box_width(sigma)
        if k == 1:
            return None
        return lambda x: as3d(cv2.blur(x, (k, k), borderType=cv2.BORDER_REFLECT))
    if sigma > _DCT_SIGMA:
        if band is None:
            return lambda x: _gaussian_dct(x, sigma)
        # The band form: the sampled Gaussian truncated at band_radius_px, reflected (and
        # reflected again, as the DCT's even extension is, where a frame is smaller than the
        # kernel): equal to the DCT path within float32 rounding on the rows the halo covers.
        lo, hi = band
        return lambda x: _gaussian_band(x, sigma, lo, hi)
    ksize = 2 * int(math.ceil(4.0 * sigma)) + 1
    if ksize == 1:  # pragma: no cover - sigma_px > 0 always gives ksize >= 3
        return None
    return lambda x: as3d(cv2.GaussianBlur(x, (ksize, ksize), sigma, sigmaY=sigma, borderType=cv2.BORDER_REFLECT))


@dataclass(frozen=True)
class Blur(ParamFilter):
    """Blur W.

    Colour space: ``gaussian`` and ``box`` average in linear light (W is decoded first in the
    display blend space) with reflected borders, so they keep the mean of W exactly (in linear
    light) and lower its variance. ``median``, ``bilateral`` and ``guided`` work on
    display-encoded values (perceptual edges); ``sigma_value`` (bilateral) and ``eps`` (guided)
    are in display-encoded units.

    Borders are reflected with the edge pixel repeated (``cba|abc``, OpenCV's BORDER_REFLECT)
    except for the median, which replicates the edge pixel.

    Kinds: ``gaussian`` (sigma ``sigma_px``, the sampled kernel truncated at radius
    ``ceil(4 sigma_px)`` and normalised; above 10 px done exactly, untruncated, in the DCT
    domain), ``box`` (odd width with the variance of that Gaussian), ``median`` (window
    ``2*round(sigma_px)+1``; windows above 5 px run on 8-bit values, so they are quantised to
    1/255 and clipped to [0, 1]), ``bilateral`` (``cv2.bilateralFilter``: a disc of radius
    ``round(1.5 sigma_px)`` capped at 15 px, spatial sigma ``sigma_px``, value sigma
    ``sigma_value`` on the sum of the channels' absolute differences),
    ``guided`` (``cv2.ximgproc.guidedFilter``, box windows of radius ``round(sigma_px)``, regulariser ``eps``,
    guided by display-encoded ``ctx.guides[guide]``, channel by channel when the channel counts
    match, else by its luma; ``guide=w`` without a ``"w"`` guide guides W by itself).

    Identity: ``sigma_px=0`` for every kind. NaN/Inf keep their own pixel and do not spread
    (see ``filters._neighbourhood``).
    """

    name: ClassVar[str] = "blur"
    colour_space: ClassVar[str] = "linear light (gaussian, box); display-encoded (median, bilateral, guided)"
    identity: ClassVar[str] = "sigma_px=0"

    sigma_px: float = param(2.0, "blur size (Gaussian sigma; median/guided radius)", unit="px", range=(0.0, 256.0))
    kind: str = param("gaussian", "blur kernel", choices=("gaussian", "box", "median", "bilateral", "guided"))
    guide: str = param("w", "guide image of the guided kind", choices=("w", "t0", "t1"))
    eps: float = param(1e-3, "guided-filter regulariser (edge threshold squared)", unit="value^2", range=(1e-6, 1.0))
    sigma_value: float = param(0.1, "bilateral value sigma", unit="value", range=(1e-4, 10.0))

    def footprint(self, height: int, width: int) -> Footprint:
        """Band form (docs/filters-in-bands.md): ``gaussian`` halo ``ceil(4 sigma_px)`` up to
        sigma 10 px, bit-identical on finite frames, within 1e-6 with NaN/Inf elsewhere in the
        frame (normalised convolution divides by a kernel sum of about 1); above 10 px the
        whole frame is blurred untruncated in the DCT domain and a band by the kernel truncated
        at ``ceil(6 sigma_px)`` (its halo), within 3e-6 (each is within 1e-6 of the exact
        blur), its halo rows read and not filtered (``halo_read_only``); whole-frame when
        that halo is over a quarter of the frame height. ``box`` halo ``width // 2``, within 1e-6 (running
        sums). ``median`` halo ``round(sigma_px)``, bit-identical; ``guided`` halo
        ``2 round(sigma_px)`` (two box means), within 1e-6; both on finite frames only (a
        non-finite pixel is filled with the frame's mean for its neighbours). ``bilateral``:
        whole-frame."""
        if self.sigma_px == 0.0:
            return Footprint()
        if self.kind == "gaussian":
            if self.sigma_px > _DCT_SIGMA:
                rows = band_radius_px(self.sigma_px)
                if 4 * rows > height:
                    return whole_frame(
                        self.name,
                        f"the band form of a Gaussian of sigma {self.sigma_px:g} px "
                        f"reads {rows} rows above and below a band: most of a frame of "
                        f"{height} rows, which the DCT path blurs faster whole",
                    )
                return Footprint(rows=rows, halo_read_only=True)
            return Footprint(rows=int(math.ceil(4.0 * self.sigma_px)))
        if self.kind == "box":
            return Footprint(rows=box_width(self.sigma_px) // 2)
        if self.kind == "median":
            return Footprint(rows=int(round(self.sigma_px)), finite_only=True)
        if self.kind == "guided":
            return Footprint(rows=2 * int(round(self.sigma_px)), finite_only=True)
        return whole_frame(
            self.name, "OpenCV's float bilateral filter builds its value-weight table over the whole frame's min..max"
        )

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.sigma_px == 0.0:
            return w.copy()
        if self.kind in ("gaussian", "box"):
            return self._linear(w, ctx)
        import cv2

        d = colour.to_display(w, ctx)
        bad = nonfinite_mask(d)
        src = np.ascontiguousarray(fill_nonfinite(d, bad))
        if self.kind == "median":
            k = 2 * int(round(self.sigma_px)) + 1
            if k == 1:
                return w.copy()
            if k <= 5:
                out = as3d(cv2.medianBlur(src, k))
            else:
                u8 = np.rint(np.clip(src, 0.0, 1.0) * 255.0).astype(np.uint8)
                out = as3d(cv2.medianBlur(u8, k)).astype(np.float32) / np.float32(255.0)
        elif self.kind == "bilateral":
            radius = min(int(round(1.5 * self.sigma_px)), _BILATERAL_MAX_RADIUS)
            if radius == 0:
                return w.copy()
            out = as3d(
                cv2.bilateralFilter(src, 2 * radius + 1, self.sigma_value, self.sigma_px, borderType=cv2.BORDER_REFLECT)
            )
        else:
            radius = int(round(self.sigma_px))
            if radius == 0:
                return w.copy()
            out = self._guided(src, w, ctx, radius)
        return colour.from_display(restore_nonfinite(out, d, bad), ctx)

    def _linear(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        # A band (ctx.frame_height set) of a Gaussian above _DCT_SIGMA takes the band form, on
        # the rows its halo makes exact: all but the halo at the band's inner edges.
        band = None
        if ctx.frame_height and self.kind == "gaussian" and self.sigma_px > _DCT_SIGMA:
            h, r = w.shape[0], band_radius_px(self.sigma_px)
            lo = r if ctx.row0 > 0 else 0
            hi = h - r if ctx.row0 + h < ctx.frame_height else h
            band = (lo, max(lo, hi))
        run = _linear_filter(self.kind, self.sigma_px, band=band)
        if run is None:
            return w.copy()
        lin = np.ascontiguousarray(colour.to_linear(w, ctx))
        bad = nonfinite_mask(lin)
        if bad is None:
            out = run(lin)
        else:  # normalised convolution: non-finite samples count as absent
            ok = (~bad).astype(np.float32)
            num = run(np.where(bad, np.float32(0), lin))
            den = run(ok)
            out = np.where(den > 1e-6, num / np.maximum(den, np.float32(1e-6)), lin)
            out = restore_nonfinite(out, lin, bad)
        if band is None:
            return colour.from_linear(out, ctx)
        # The inner halo rows stay W's own: encoding them (display blend space) would cost
        # each band its halo again.
        lo, hi = band
        out[lo:hi] = colour.from_linear(out[lo:hi], ctx)
        out[:lo], out[hi:] = w[:lo], w[hi:]
        return out

    def _guided(self, src: np.ndarray, w: np.ndarray, ctx: FrameContext, radius: int) -> np.ndarray:
        # One-channel guides only: OpenCV's three-channel guide path degrades to a plain box
        # filter for [0, 1] data (its covariance determinants are tiny). Channel c of W is
        # guided by channel c of the guide when their channel counts match, else by its luma.
        import cv2

        guide = self._guide(w, ctx)
        if guide is None:
            guide = src
        elif guide.shape[2] != src.shape[2]:
            guide = colour.luma(guide)[:, :, None]
        out = np.empty_like(src)
        for c in range(src.shape[2]):
            g = np.ascontiguousarray(guide[:, :, min(c, guide.shape[2] - 1)])
            out[:, :, c] = cv2.ximgproc.guidedFilter(g, np.ascontiguousarray(src[:, :, c]), radius, self.eps)
        # Rounding can make a window variance slightly negative: never emit NaN for finite input.
        return np.where(np.isfinite(out), out, src)

    def _guide(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray | None:
        """The display-encoded guide image, or None to guide W by itself."""
        try:
            g = ctx.guides[self.guide]
        except KeyError:
            if self.guide != "w":
                raise FilterError(
                    f"blur: guide={self.guide} needs the pipeline's {self.guide!r} guide image, "
                    f"but this frame has none (guides given: {sorted(ctx.guides) or 'none'}); "
                    "use guide=w to guide by W itself"
                ) from None
            return None
        g = np.asarray(g)
        if g.ndim == 2:
            g = g[:, :, None]
        if g.ndim != 3 or g.shape[:2] != w.shape[:2] or g.dtype.kind != "f" or g.shape[2] < 1:
            raise FilterError(
                f"blur: guide {self.guide!r} must be a float H x W x C image of W's size "
                f"{w.shape[:2]}, got shape {g.shape} and dtype {g.dtype}"
            )
        g = g[:, :, :3] if g.shape[2] >= 3 else g[:, :, :1]
        g = colour.to_display(g.astype(np.float32, copy=False), ctx)
        return np.nan_to_num(g, nan=0.0, posinf=1.0, neginf=0.0).astype(np.float32, copy=False)


def blur(
    w: np.ndarray,
    sigma_px: float = 2.0,
    kind: str = "gaussian",
    guide: str = "w",
    eps: float = 1e-3,
    sigma_value: float = 0.1,
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Blur`."""
    return Blur(sigma_px, kind, guide, eps, sigma_value)(w, ctx)
