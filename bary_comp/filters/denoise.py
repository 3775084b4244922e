"""Denoising of W in space: Intel Open Image Denoise (the default), and the classical edge-aware
filters (guided by the paintings or by W), non-local means, total variation and wavelet
shrinkage. The temporal denoiser is :mod:`filters.denoise_temporal`.

A W rendered by a path tracer at few samples per pixel carries its noise straight into the
painting: every grain of W is a grain of T1 showing through T0. A plain blur removes the grain
and the detail alike; these filters keep edges (of W, or of the paintings) while they remove it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import ClassVar

import numpy as np

from . import colour
from ._neighbourhood import as3d, nonfinite_mask
from .base import Footprint, FrameContext, whole_frame
from .denoise_aux import check_pass, read_pass
from .denoise_common import PREFILTER_PX, bounded, display_finite, finite_range, prefilter
from .denoise_guard import guarded_level, safeguard, texture_ratio
from .denoise_level import GAIN, kept_px, method_level, noise_sigma
from .denoise_oidn import QUALITIES, aligned_start, available, band_rows_needed, oidn_rgb
from .denoise_temporal import DenoiseTemporal, denoise_temporal
from .errors import FilterError
from .params import ParamFilter, param

__all__ = ["Denoise", "DenoiseTemporal", "denoise", "denoise_temporal", "noise_sigma"]

#: OIDN runs on whole frames up to this many pixels (4096 x 2304), in bands above.
OIDN_WHOLE_PIXELS = 4096 * 2304
#: A prefilter narrower than this (px) leaves the guide as it is.
MIN_PREFILTER_PX = 0.25
#: The classical methods, whose level comes from the noise of the frame.
CLASSICAL = ("guided", "bilateral", "nlmeans", "tv", "wavelet")
METHODS = ("oidn", *CLASSICAL)


def _linear_mean_kept(x: np.ndarray, out: np.ndarray, sigma_px: float) -> np.ndarray:
    """The display-encoded result ``out`` of denoising W, in linear light, with W's own local
    mean in linear light above the scale ``sigma_px``: ``G(x) + (y - G(y))`` for W ``x`` (linear
    light) and the result ``y`` and a Gaussian ``G`` of ``sigma_px`` (reflected borders).

    Two reasons. A path tracer's noise has mean 0 in linear light; averaged as display-encoded
    values it darkens (the mean of a concave curve of the samples is below the curve of their
    mean), and ``G(x)`` is the unbiased mean. And a denoiser that keeps edges by thresholds
    flattens texture finer than its threshold; below ``sigma_px`` it decides the detail, above
    it W's own linear mean does, as a Gaussian blur would. Returns linear light."""
    import cv2

    y = colour.srgb_decode(out.astype(np.float32, copy=False))
    diff = np.ascontiguousarray(x - y, dtype=np.float32)
    y += as3d(cv2.GaussianBlur(diff, (0, 0), sigma_px, borderType=cv2.BORDER_REFLECT))
    return y


def _guide_image(name: str, fname: str, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
    """The display-encoded, finite guide image ``name`` of this frame."""
    try:
        g = ctx.guides[name]
    except KeyError:
        raise FilterError(
            f"{fname}: guide={name} needs the pipeline's {name!r} guide image, but this frame has "
            f"none (guides given: {sorted(ctx.guides) or 'none'}); use guide=w to guide by W itself"
        ) from None
    g = np.asarray(g)
    if g.ndim == 2:
        g = g[:, :, None]
    if g.ndim != 3 or g.shape[:2] != w.shape[:2] or g.dtype.kind != "f" or g.shape[2] < 1:
        raise FilterError(
            f"{fname}: guide {name!r} must be a float H x W x C image of W's size {w.shape[:2]}, "
            f"got shape {g.shape} and dtype {g.dtype}"
        )
    g = g[:, :, :3] if g.shape[2] >= 3 else g[:, :, :1]
    g = colour.to_display(g.astype(np.float32, copy=False), ctx)
    return np.ascontiguousarray(np.nan_to_num(g, nan=0.0, posinf=1.0, neginf=0.0), dtype=np.float32)


@dataclass(frozen=True)
class Denoise(ParamFilter):
    """Remove the sampling noise of a rendered W while keeping its edges (or the paintings').

    Colour space: linear light for ``oidn`` (the default); display-encoded values for the
    classical methods.

    ``method=oidn`` (the default): Intel Open Image Denoise, the denoiser the renderers ship,
    a neural network trained on path-traced images (through ``pyoidn``, on the CPU; see
    :mod:`filters.denoise_oidn`). It denoises W in linear light as a high-dynamic-range image
    (values above 1 pass; negative values count as 0), ``inputScale`` 1, at ``quality``
    ``high`` (final frames), ``balanced`` or ``fast`` (previews). ``albedo`` and ``normal`` name
    the render's albedo and normal passes (a file or sequence, or W's own multilayer render
    holding them as layers, see :mod:`filters.denoise_aux`), which OIDN uses to keep the
    edges of the geometry and of the textures; a normal pass needs an albedo pass. The result
    is ``w + strength * (oidn(w) - w)``, so ``strength`` is at most 1 here; 1-channel W is
    denoised as grey. OIDN keeps no state between frames and needs no noise level. Band form:
    a band with 111 rows of halo, cut to start on the frame's grid of 16 rows, gives the whole
    frame's result bit for bit (docs/filters-in-bands.md); it costs 1.4 times the work in the
    pipeline's bands, so frames up to 4096 x 2304 run whole (OIDN bounds its own memory by
    tiling), larger ones in bands. Non-finite pixels enter OIDN as 0 and keep their own value.

    The classical methods work on display-encoded values (W is encoded first in the linear
    blend space), where a path tracer's noise is closer to uniform over the tones;
    ``noise_value`` and ``edge_value`` are in display-encoded units. The noise level ``sigma``
    is ``noise_value``, or (``noise_value=0``) estimated on each frame from its finest detail,
    robustly (fireflies do not raise it), with the share ``nu`` of that detail that is noise
    (:mod:`filters.denoise_level`). Each method is set from
    ``level = gain * strength * sigma * nu^4`` (``gain * strength * noise_value`` when given)
    with the per-method gains of :data:`~filters.denoise_level.GAIN`:

    - ``guided``: He's guided filter (``cv2.ximgproc.guidedFilter``), box windows of radius
      ``radius_px``, regulariser ``edge^2``, guided by display-encoded ``ctx.guides[guide]``
      channel by channel when the channel counts match, else by its luma; ``guide=w`` guides W
      by itself. Edges of the guide whose contrast is above ``edge`` are kept.
    - ``bilateral``: joint (cross) bilateral filter (``cv2.ximgproc.jointBilateralFilter``)
      with the guide's differences as the range term: window ``2*radius_px+1``, spatial sigma
      ``radius_px/2``, range sigma ``edge``; ``guide=w`` takes the range term from W
      prefiltered by a 1 px Gaussian, so that the grain does not count as edges.
    - ``nlmeans``: non-local means (``skimage.restoration.denoise_nl_means``, fast mode,
      5x5 patches, search distance ``radius_px``, ``h = level``, ``sigma`` given so that the
      patch distances are corrected for the noise).
    - ``tv``: total-variation (ROF) denoising by Chambolle's projection
      (``skimage.restoration.denoise_tv_chambolle``, ``weight = level``).
    - ``wavelet``: VisuShrink soft thresholding of the Daubechies-1 wavelet coefficients
      (``skimage.restoration.denoise_wavelet``, ``sigma = level``, per channel), cycle-spun.

    ``edge`` is ``edge_value * strength``, or (``edge_value=0``) ``level``.
    ``guide`` and ``edge_value`` apply to guided and bilateral, ``radius_px`` to guided,
    bilateral and nlmeans.

    A painting as the guide (``guide=t1``, ``guide=t0``) is a trap where W's edges are not the
    painting's: the guide's edges are kept and W's own (shadows, the lit side of each object)
    are smoothed away, and the guided filter's local linear model copies the painting's texture
    into W. On the benchmark's Cycles scenes (docs/benchmarks.md, Denoise) ``guided`` by T1
    loses to a plain Gaussian on 10 of 16 cases and is worse than no denoising on three (a
    textured wall at 64 samples per pixel: 34.89 dB against 38.24 for the raw W, 39.81 for
    OIDN). It helps where W's structure lies on the painting's (a ground whose blotches the
    painting has too, at 4 samples: 30.41 dB against 28.82 guided by W).

    Then W's own local mean in linear light is kept above the scale
    :func:`~filters.denoise_level.kept_px` (0.5 px + 8 px per unit of ``sigma``, at most 1.5 px):
    ``G(x) + (y - G(y))`` for W ``x``, the result ``y`` and that Gaussian ``G``, since a path
    tracer's noise has mean 0 in linear light and its display-encoded mean is darker. The
    bilateral's own guide (``guide=w``) is prefiltered by ``nu^4`` px; the wavelet method is
    VisuShrink over the mean of four shifts of one pixel (``skimage.restoration.cycle_spin``).

    With the level estimated (``noise_value=0``), a safeguard (:mod:`filters.denoise_guard`):
    the result is mixed with the plain Gaussian of W (0.3-1.0 px) that Stein's unbiased risk
    estimate picks for the frame, ``a y + (1 - a) G x``, ``a`` 0.6-0.7 and lower where W has
    texture of its own (a texture ratio of the 2x2 block means' detail against the pixels'),
    where the level of guided, tv and wavelet is lowered too; the guided filter's edge is at
    most 0.6. An edge-aware smoother keeps the noise or flattens the texture there, and a plain
    Gaussian of the right width does neither badly. On textured W at few samples per pixel
    they are still no better than that Gaussian by much: OIDN is.

    Every classical result is clipped to the per-channel range of the input frame's finite
    values: the maximum principle that the bilateral, NL-means and TV results satisfy by
    construction, and that the guided filter and wavelet shrinkage can break by a little at
    edges. A constant W stays constant.

    Identity: ``strength=0``; also, for the classical methods, a W without measurable noise
    when ``noise_value=0`` and ``edge_value=0``. NaN/Inf keep their own pixel and do not
    spread (see ``filters._neighbourhood``).

    The recorded filtergraph always names the method (``denoise=method=oidn``), so a recipe
    renders with the method it was made with whatever the default becomes.
    """

    name: ClassVar[str] = "denoise"
    colour_space: ClassVar[str] = "linear light (oidn); display-encoded (the classical methods)"
    identity: ClassVar[str] = "strength=0"

    strength: float = param(
        1.0,
        "denoising strength (oidn: share of its result; others: multiplies the noise level)",
        unit="x",
        range=(0.0, 4.0),
    )
    method: str = param("oidn", "denoiser", choices=METHODS)
    guide: str = param(
        "w",
        "edge image of guided and bilateral; t1/t0 only where W's edges are the painting's (a trap "
        "elsewhere: guided by T1 lost to a plain blur on 10 of 16 Cycles renders, below no denoising on 3)",
        choices=("w", "t1", "t0"),
    )
    radius_px: int = param(3, "window radius (guided, bilateral); search distance (nlmeans)", unit="px", range=(1, 32))
    noise_value: float = param(
        0.0, "noise standard deviation of W (0 = estimated per frame; not oidn)", unit="value", range=(0.0, 1.0)
    )
    edge_value: float = param(
        0.0, "edge contrast kept by guided and bilateral (0 = from the noise)", unit="value", range=(0.0, 1.0)
    )
    quality: str = param("high", "OIDN's quality (oidn only)", choices=tuple(QUALITIES))
    albedo: str = param("", "the render's albedo pass: a file, a sequence or W's own layers (oidn only)", path=True)
    normal: str = param("", "the render's normal pass, with an albedo pass (oidn only)", path=True)

    def _check(self) -> None:
        if self.method == "oidn":
            if self.strength > 1.0:
                raise self._fail("strength", "method=oidn mixes W and OIDN's result: strength is in [0, 1]")
            if self.normal and not self.albedo:
                raise self._fail("normal", "OIDN takes a normal pass only with an albedo pass (albedo=...)")
        else:
            for option, default in (("quality", "high"), ("albedo", ""), ("normal", "")):
                if getattr(self, option) != default:
                    raise self._fail(option, f"{option} is an option of method=oidn, not of method={self.method}")

    def options(self, *, all_options: bool = False) -> list[tuple[str, str]]:
        """As every filter's, but the method always written: the default method has changed
        before, and a recorded chain must not change with it."""
        out = super().options(all_options=all_options)
        if self.strength != 0.0 and all(k != "method" for k, _ in out):
            at = 1 if out and out[0][0] == "strength" else 0
            out.insert(at, ("method", self.method))
        return out

    def preflight(self, width: int, height: int) -> None:
        if self.method != "oidn" or self.strength == 0.0:
            return
        if not available():
            raise FilterError(
                "denoise: method=oidn needs Open Image Denoise (the pyoidn package), which does not run here; "
                "install pyoidn or choose another method (bilateral, nlmeans, tv, wavelet, guided)"
            )
        for kind in ("albedo", "normal"):
            if getattr(self, kind):
                check_pass(kind, getattr(self, kind), width, height)

    def footprint(self, height: int, width: int) -> Footprint:
        if self.strength == 0.0:
            return Footprint()
        if self.method == "oidn":
            if height * width <= OIDN_WHOLE_PIXELS:
                return whole_frame(
                    self.name,
                    "OIDN is cheaper on the whole frame (its band form needs 111 rows of halo, 1.4 times the "
                    "work in the pipeline's bands) and keeps its own memory bounded by tiling the frame",
                )
            return Footprint(rows=band_rows_needed())
        why = {
            "tv": "total variation is a global minimisation over the frame",
            "wavelet": "the wavelet shrinkage thresholds come from the whole frame's coefficients",
        }.get(self.method, "the noise level is estimated on the whole frame")
        if self.method not in ("tv", "wavelet") and self.noise_value:
            why = "the result is clipped to the whole frame's finite range"
        return whole_frame(self.name, why)

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.strength == 0.0:
            return w.copy()
        if self.method == "oidn":
            return self._oidn(w, ctx)
        d, bad = display_finite(w, ctx)
        ratio = 1.0
        if self.noise_value:
            sigma, damping = self.noise_value, 1.0
            level = GAIN[self.method] * self.strength * sigma
        else:
            level, sigma, damping = method_level(self.method, self.strength, d)
            ratio = texture_ratio(d)
            level = guarded_level(self.method, level, ratio)
        edge = self.strength * self.edge_value or level
        if self.method in ("guided", "bilateral"):
            if edge == 0.0:
                return w.copy()
            if self.method == "guided":
                guide = d if self.guide == "w" else _guide_image(self.guide, self.name, w, ctx)
                out = self._guided(d, guide, edge)
            else:
                guide = (
                    self._own_guide(d, damping) if self.guide == "w" else _guide_image(self.guide, self.name, w, ctx)
                )
                out = self._bilateral(d, guide, edge)
        else:
            if level == 0.0:
                return w.copy()
            out = self._restoration(d, level, sigma).reshape(d.shape)  # skimage drops one channel
        lo, hi = finite_range([w])
        x = colour.srgb_decode(d)  # W in linear light, for the kept mean and the safeguard
        y = _linear_mean_kept(x, out, kept_px(sigma))
        if not self.noise_value:
            y = safeguard(self.method, x, y, ratio, sigma)
        return bounded(colour.from_linear(y, ctx), w, bad, lo, hi)

    @staticmethod
    def _own_guide(d: np.ndarray, damping: float) -> np.ndarray:
        # W as its own range guide is prefiltered, so that its grain does not count as edges
        # (unfiltered, the bilateral gained 2.3 dB less on the project's Cycles frames); less
        # where W has texture of its own (damping), so that it is not blurred out of the guide.
        sigma_px = PREFILTER_PX * damping
        return prefilter(d, sigma_px) if sigma_px >= MIN_PREFILTER_PX else d

    def _oidn(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        row0, height = ctx.rows_of(w.shape[0])
        skip = aligned_start(row0)  # the top rows of a band, to start on OIDN's grid
        if skip >= w.shape[0]:
            return w.copy()
        lin = colour.to_linear(w[skip:], ctx)
        bad = nonfinite_mask(w[skip:])
        x = np.maximum(np.nan_to_num(lin, nan=0.0, posinf=0.0, neginf=0.0), 0.0).astype(np.float32, copy=False)
        grey = x.shape[2] == 1
        if grey:
            x = np.repeat(x, 3, axis=2)
        passes = {
            kind: read_pass(kind, spec, ctx.frame, row0 + skip, x.shape[0], w.shape[1], height) if spec else None
            for kind, spec in (("albedo", self.albedo), ("normal", self.normal))
        }
        den = oidn_rgb(x, passes["albedo"], passes["normal"], quality=self.quality)
        if grey:
            den = den.mean(axis=2, keepdims=True, dtype=np.float32)
        if self.strength != 1.0:
            den = lin + np.float32(self.strength) * (den - lin)
        out = np.array(w, dtype=np.float32)
        out[skip:] = colour.from_linear(den, ctx)
        if bad is not None:
            out[skip:][bad] = w[skip:][bad]
        return out

    def _guided(self, d: np.ndarray, guide: np.ndarray, edge: float) -> np.ndarray:
        # One-channel guides only (OpenCV's three-channel path degrades to a box filter for
        # [0, 1] data: see filters.blur).
        import cv2

        if guide.shape[2] != d.shape[2]:
            guide = np.ascontiguousarray(colour.luma(guide)[:, :, None])
        out = np.empty_like(d)
        for c in range(d.shape[2]):
            g = np.ascontiguousarray(guide[:, :, min(c, guide.shape[2] - 1)])
            out[:, :, c] = cv2.ximgproc.guidedFilter(g, np.ascontiguousarray(d[:, :, c]), self.radius_px, edge * edge)
        return np.where(np.isfinite(out), out, d)

    def _bilateral(self, d: np.ndarray, guide: np.ndarray, edge: float) -> np.ndarray:
        import cv2

        r = self.radius_px
        return as3d(
            cv2.ximgproc.jointBilateralFilter(
                guide, d, 2 * r + 1, edge, max(r / 2.0, 0.5), borderType=cv2.BORDER_REFLECT
            )
        )

    def _restoration(self, d: np.ndarray, level: float, sigma: float) -> np.ndarray:
        from skimage import restoration

        if self.method == "nlmeans":
            return restoration.denoise_nl_means(
                d,
                h=level,
                sigma=sigma,
                patch_size=5,
                patch_distance=self.radius_px,
                fast_mode=True,
                channel_axis=-1,
            )
        if self.method == "tv":
            return restoration.denoise_tv_chambolle(d, weight=level, channel_axis=-1)
        # Cycle spinning (the mean over the four shifts of one pixel): Haar shrinkage alone
        # leaves blocks, and gained 2 dB less on the benchmark.
        return restoration.cycle_spin(
            d,
            partial(
                restoration.denoise_wavelet,
                sigma=level,
                wavelet="db1",
                mode="soft",
                method="VisuShrink",
                convert2ycbcr=False,
                rescale_sigma=True,
                channel_axis=-1,
            ),
            max_shifts=1,
            channel_axis=-1,
        )


def denoise(
    w: np.ndarray,
    strength: float = 1.0,
    method: str = "oidn",
    guide: str = "w",
    radius_px: int = 3,
    noise_value: float = 0.0,
    edge_value: float = 0.0,
    quality: str = "high",
    albedo: str = "",
    normal: str = "",
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Denoise`."""
    return Denoise(strength, method, guide, radius_px, noise_value, edge_value, quality, albedo, normal)(w, ctx)
