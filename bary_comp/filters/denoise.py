"""Denoising of W: edge-aware (guided by the paintings or by W), non-local means, total
variation and wavelet shrinkage, in space; and a temporal mean along the optical flow.

A W rendered by a path tracer at few samples per pixel carries its noise straight into the
painting: every grain of W is a grain of T1 showing through T0. A plain blur removes the grain
and the detail alike; these filters keep edges (of W, or of the paintings) while they remove it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import colour
from ._flow import flow_of_lumas, flow_size, pixel_grid
from ._neighbourhood import as3d, fill_nonfinite, nonfinite_mask, restore_nonfinite
from .base import Footprint, FrameContext, whole_frame
from .errors import FilterError
from .params import ParamFilter, param

#: MAD of Gaussian noise over its standard deviation (Donoho's robust estimator).
_MAD_TO_SIGMA = 0.6744897501960817
#: Per method: the method's smoothing setting at strength 1, as a multiple of the noise sigma
#: (NL-means ``h``, TV ``weight``, wavelet ``sigma``, the guided/bilateral edge threshold).
#: Chosen on the Cycles frames of benchmarks/denoise.py (16 against 1024 samples per pixel):
#: the best W PSNR is near strength 1 for each. They are large because a path tracer's noise is
#: heavy-tailed: its standard deviation is about twice what the robust estimate measures.
_GAIN = {"guided": 4.0, "bilateral": 9.0, "nlmeans": 4.0, "tv": 2.0, "wavelet": 2.0}
#: Temporal: the similarity threshold of a warped neighbour, as a multiple of the noise sigma.
_TEMPORAL_GAIN = 1.5
#: Gaussian prefilter (px) of the images that the temporal filter compares and computes flow on.
_PREFILTER_PX = 1.0


def noise_sigma(d: np.ndarray) -> float:
    """Standard deviation of the white noise in ``d`` (finite ``H x W x C``), estimated robustly.

    Donoho's estimator on the finest diagonal Haar detail: for white noise of deviation s,
    ``(a - b - c + e) / 2`` over each 2x2 block has deviation s too, and its median absolute
    value over 0.6745 ignores the few blocks that straddle an edge. Averaged over the channels.
    An image smaller than 2x2 has no noise to measure (0).
    """
    h, w = (d.shape[0] // 2) * 2, (d.shape[1] // 2) * 2
    if h == 0 or w == 0:
        return 0.0
    x = d[:h, :w].astype(np.float64)
    hh = (x[0::2, 0::2] - x[0::2, 1::2] - x[1::2, 0::2] + x[1::2, 1::2]) / 2.0
    mad = np.median(np.abs(hh).reshape(-1, d.shape[2]), axis=0)
    return float(np.mean(mad) / _MAD_TO_SIGMA)


def _display(w: np.ndarray, ctx: FrameContext) -> tuple[np.ndarray, np.ndarray | None]:
    """W display-encoded with its non-finite values filled (and where they were)."""
    d = colour.to_display(w, ctx)
    bad = nonfinite_mask(d)
    return np.ascontiguousarray(fill_nonfinite(d, bad), dtype=np.float32), bad


def _finite_range(images: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel min and max of the finite values of ``images`` (NaN where a channel has none)."""
    c = images[0].shape[2]
    lo = np.full(c, np.inf, dtype=np.float32)
    hi = np.full(c, -np.inf, dtype=np.float32)
    for x in images:
        if np.isfinite(x).all():
            # Channels as contiguous rows: reducing over the interleaved axis is 6x slower.
            rows = np.ascontiguousarray(x.reshape(-1, c).T)
            lo, hi = np.minimum(lo, rows.min(axis=1)), np.maximum(hi, rows.max(axis=1))
        else:
            ok = np.isfinite(x)
            lo = np.minimum(lo, np.where(ok, x, np.inf).min(axis=(0, 1)))
            hi = np.maximum(hi, np.where(ok, x, -np.inf).max(axis=(0, 1)))
    none = lo > hi
    return np.where(none, np.nan, lo), np.where(none, np.nan, hi)


def _bounded(out: np.ndarray, w: np.ndarray, bad: np.ndarray | None, lo, hi) -> np.ndarray:
    """``out`` clipped to [lo, hi] per channel, the non-finite pixels of ``w`` restored."""
    out = np.clip(out, lo, hi).astype(np.float32, copy=False)
    return restore_nonfinite(out, w, bad)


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

    Colour space: display-encoded values (W is encoded first in the linear blend space), where
    a path tracer's noise is closer to uniform over the tones; ``noise_value`` and
    ``edge_value`` are in display-encoded units.

    The noise level ``sigma`` is ``noise_value``, or (``noise_value=0``) estimated on each
    frame from its finest diagonal Haar detail (:func:`noise_sigma`). Each method is set from
    ``level = gain * strength * sigma``, with the per-method gains of ``_GAIN`` (guided 4,
    bilateral 9, nlmeans 4, tv 2, wavelet 2):

    - ``guided``: He's guided filter (``cv2.ximgproc.guidedFilter``), box windows of radius
      ``radius_px``, regulariser ``edge^2``, guided by display-encoded ``ctx.guides[guide]``
      channel by channel when the channel counts match, else by its luma; ``guide=w`` guides W
      by itself. Edges of the guide whose contrast is above ``edge`` are kept; guided by a
      painting alone, its local linear model also copies the painting's texture into W and
      smooths W's own edges that the painting lacks (shadows): see docs/benchmarks.md.
    - ``bilateral``: joint (cross) bilateral filter (``cv2.ximgproc.jointBilateralFilter``)
      with the guide's differences as the range term: window ``2*radius_px+1``, spatial sigma
      ``radius_px/2``, range sigma ``edge``; ``guide=w`` takes the range term from W
      prefiltered by a 1 px Gaussian, so that the grain does not count as edges.
    - ``nlmeans``: non-local means (``skimage.restoration.denoise_nl_means``, fast mode,
      5x5 patches, search distance ``radius_px``, ``h = level``, ``sigma`` given so that the
      patch distances are corrected for the noise).
    - ``tv``: total-variation (ROF) denoising by Chambolle's projection
      (``skimage.restoration.denoise_tv_chambolle``, ``weight = level``).
    - ``wavelet``: BayesShrink soft thresholding of the Daubechies-1 wavelet coefficients
      (``skimage.restoration.denoise_wavelet``, ``sigma = level``, per channel).

    ``edge`` is ``edge_value * strength``, or (``edge_value=0``) ``level``.
    ``guide`` and ``edge_value`` apply to guided and bilateral, ``radius_px`` to guided,
    bilateral and nlmeans.

    Every result is clipped to the per-channel range of the input frame's finite values: the
    maximum principle that the bilateral, NL-means and TV results satisfy by construction, and
    that the guided filter and wavelet shrinkage can break by a little at edges. A constant W
    stays constant.

    Identity: ``strength=0``; also a W without measurable noise when ``noise_value=0`` and
    ``edge_value=0``. NaN/Inf keep their own pixel and do not spread (see
    ``filters._neighbourhood``).
    """

    name: ClassVar[str] = "denoise"
    colour_space: ClassVar[str] = "display-encoded"
    identity: ClassVar[str] = "strength=0"

    strength: float = param(1.0, "denoising strength (multiplies the noise level)", unit="x", range=(0.0, 4.0))
    method: str = param("bilateral", "denoiser", choices=("guided", "bilateral", "nlmeans", "tv", "wavelet"))
    guide: str = param("w", "edge image of guided and bilateral", choices=("w", "t1", "t0"))
    radius_px: int = param(3, "window radius (guided, bilateral); search distance (nlmeans)", unit="px", range=(1, 32))
    noise_value: float = param(
        0.0, "noise standard deviation of W (0 = estimated per frame)", unit="value", range=(0.0, 1.0)
    )
    edge_value: float = param(
        0.0, "edge contrast kept by guided and bilateral (0 = from the noise)", unit="value", range=(0.0, 1.0)
    )

    def footprint(self, height: int, width: int) -> Footprint:
        if self.strength == 0.0:
            return Footprint()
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
        d, bad = _display(w, ctx)
        sigma = self.noise_value or noise_sigma(d)
        level = _GAIN[self.method] * self.strength * sigma
        edge = self.strength * self.edge_value or level
        if self.method in ("guided", "bilateral"):
            if edge == 0.0:
                return w.copy()
            if self.method == "guided":
                guide = d if self.guide == "w" else _guide_image(self.guide, self.name, w, ctx)
                out = self._guided(d, guide, edge)
            else:
                # W as its own range guide is prefiltered: unfiltered, its grain counts as edges
                # and survives (2.3 dB less on the benchmark, at its best strength).
                guide = _prefilter(d) if self.guide == "w" else _guide_image(self.guide, self.name, w, ctx)
                out = self._bilateral(d, guide, edge)
        else:
            if level == 0.0:
                return w.copy()
            out = self._restoration(d, level, sigma).reshape(d.shape)  # skimage drops one channel
        lo, hi = _finite_range([w])
        return _bounded(colour.from_display(out.astype(np.float32, copy=False), ctx), w, bad, lo, hi)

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
        return restoration.denoise_wavelet(
            d,
            sigma=level,
            wavelet="db1",
            mode="soft",
            method="BayesShrink",
            channel_axis=-1,
            convert2ycbcr=False,
            rescale_sigma=True,
        )


def denoise(
    w: np.ndarray,
    strength: float = 1.0,
    method: str = "bilateral",
    guide: str = "w",
    radius_px: int = 3,
    noise_value: float = 0.0,
    edge_value: float = 0.0,
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Denoise`."""
    return Denoise(strength, method, guide, radius_px, noise_value, edge_value)(w, ctx)


def _prefilter(d: np.ndarray) -> np.ndarray:
    import cv2

    return as3d(cv2.GaussianBlur(d, (0, 0), _PREFILTER_PX, borderType=cv2.BORDER_REFLECT))


def _flow_lumas(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Luma of two prefiltered display-encoded frames at the flow size."""
    import cv2

    size = flow_size(*a.shape[:2])

    def small(x: np.ndarray) -> np.ndarray:
        return colour.luma(
            as3d(cv2.resize(x, size, interpolation=cv2.INTER_AREA)) if size != (x.shape[1], x.shape[0]) else x
        )

    return small(a), small(b)


def _warp(x: np.ndarray, maps: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    import cv2

    return as3d(cv2.remap(x, maps[0], maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE))


def _flow_maps(cur: np.ndarray, other: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``cv2.remap`` maps from DIS optical flow (full resolution, px) from ``cur`` to ``other``
    (prefiltered frames), as in filters.temporal: ``cur(x)`` matches ``other(x + flow(x))``."""

    h, w = cur.shape[:2]
    flow = flow_of_lumas(*_flow_lumas(cur, other), h, w)
    if flow is None:
        return None
    gx, gy = pixel_grid(h, w)
    return gx + flow[..., 0], gy + flow[..., 1]


@dataclass(frozen=True)
class DenoiseTemporal(ParamFilter):
    """Average W with its neighbouring frames along the optical flow, where they agree.

    Colour space: display-encoded values, as :class:`Denoise`.

    Each neighbour within ``radius_frames`` is warped onto the current frame with DIS optical
    flow (``cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_FAST)`` on 8-bit luma,
    downscaled to at most 480 px, of the frames prefiltered by a 1 px Gaussian so that the
    flow follows the picture rather than the grain; ``motion=none``: not warped). A warped
    neighbour counts, per pixel, with the weight ``exp(-m / (2 t^2))``, where ``m`` is the
    mean over the channels of the squared difference of the prefiltered current frame and
    the prefiltered warped neighbour, and ``t = 1.5 * strength * sigma`` (``sigma`` is
    ``noise_value``, or estimated on the current frame as in :class:`Denoise`). The current
    frame counts with weight 1. So the noise is averaged where the flow found the same
    surface, and occlusions, flow errors and changes of the lighting are left alone (no
    ghosting). Windows stop at the ends of the sequence.

    The result is a weighted mean of the frames of the window, clipped to their per-channel
    finite range. Identity: ``strength=0`` or ``radius_frames=0``; also a frame without
    neighbours, and a W without measurable noise when ``noise_value=0``. Non-finite neighbour
    samples count with weight 0; a non-finite current pixel stays as it is.
    """

    name: ClassVar[str] = "denoise_temporal"
    colour_space: ClassVar[str] = "display-encoded"
    identity: ClassVar[str] = "strength=0 or radius_frames=0"

    radius_frames: int = param(2, "frames on each side of the current one", unit="frames", range=(0, 8))
    strength: float = param(1.0, "similarity threshold (multiplies the noise level)", unit="x", range=(0.0, 4.0))
    motion: str = param("flow", "motion compensation", choices=("flow", "none"))
    noise_value: float = param(
        0.0, "noise standard deviation of W (0 = estimated per frame)", unit="value", range=(0.0, 1.0)
    )

    def footprint(self, height: int, width: int) -> Footprint:
        if self.strength == 0.0 or self.radius_frames == 0:
            return Footprint()
        return whole_frame(
            self.name,
            "the optical flow is computed on the downscaled whole frame, and "
            "the noise level and the clipping range are the whole frame's",
        )

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.strength == 0.0 or self.radius_frames == 0:
            return w.copy()
        others = []
        for off in range(-self.radius_frames, self.radius_frames + 1):
            if off == 0 or off not in ctx.neighbours:
                continue
            nb = ctx.neighbours[off]
            if not isinstance(nb, np.ndarray) or nb.shape != w.shape or nb.dtype.kind != "f":
                raise FilterError(
                    f"{self.name}: neighbour {off:+d} must be a float array of W's shape {w.shape}, "
                    f"got {getattr(nb, 'shape', type(nb).__name__)}"
                )
            others.append(nb.astype(np.float32, copy=False))
        if not others:
            return w.copy()
        d, bad = _display(w, ctx)
        t = self.strength * (self.noise_value or _TEMPORAL_GAIN * noise_sigma(d))
        if t == 0.0:
            return w.copy()
        ref = _prefilter(d)
        num = d.astype(np.float32, copy=True)
        den = np.ones_like(d)
        for nb in others:
            nd = colour.to_display(nb, ctx).astype(np.float32, copy=False)
            ok = np.isfinite(nd)
            finite = bool(ok.all())
            if not finite:
                nd = np.where(ok, nd, d)
            near = _prefilter(nd)
            maps = _flow_maps(ref, near) if self.motion == "flow" else None
            if maps is not None:
                nd = _warp(nd, maps)
                near = _prefilter(nd)  # cheaper than a second warp
                if not finite:
                    ok = _warp(ok.astype(np.float32), maps) > 0.999
            diff = near - ref
            diff *= diff
            m = diff[:, :, :1].copy()  # mean over the channels, without a strided reduction
            for c in range(1, diff.shape[2]):
                m += diff[:, :, c : c + 1]
            wt = np.exp(m * np.float32(-0.5 / (t * t * diff.shape[2])))
            if not finite:
                wt = wt * ok
            num += wt * nd
            den += wt
        lo, hi = _finite_range([w, *others])
        return _bounded(colour.from_display(num / den, ctx), w, bad, lo, hi)


def denoise_temporal(
    w: np.ndarray,
    radius_frames: int = 2,
    strength: float = 1.0,
    motion: str = "flow",
    noise_value: float = 0.0,
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`DenoiseTemporal` (needs ``ctx.neighbours`` to do anything)."""
    return DenoiseTemporal(radius_frames, strength, motion, noise_value)(w, ctx)
