"""Temporal denoising of W: a mean of the neighbouring frames along the optical flow, where they
agree with the current frame."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import colour
from ._flow import flow_of_lumas, flow_size, pixel_grid
from ._neighbourhood import as3d
from .base import Footprint, FrameContext, whole_frame
from .denoise_common import bounded, display_finite, finite_range, prefilter
from .denoise_level import noise_sigma
from .errors import FilterError
from .params import ParamFilter, param

#: The similarity threshold of a warped neighbour, as a multiple of the noise of the raw W: on
#: the raw W itself, and after other filters (a spatial denoiser), which leave little noise.
_RAW_GAIN = 1.5
_AFTER_GAIN = 0.3
#: A warped neighbour is clamped to the current frame's local mean +- this many local standard
#: deviations (over 3x3 pixels), per channel.
_CLAMP_STD = 1.0
_CLAMP_PX = 3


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


def _local_range(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per channel, the local mean -+ _CLAMP_STD local standard deviations over 3x3 pixels."""
    import cv2

    k = (_CLAMP_PX, _CLAMP_PX)
    mean = as3d(cv2.blur(d, k, borderType=cv2.BORDER_REFLECT))
    sq = as3d(cv2.blur(d * d, k, borderType=cv2.BORDER_REFLECT))
    spread = np.float32(_CLAMP_STD) * np.sqrt(np.maximum(sq - mean * mean, 0.0))
    return mean - spread, mean + spread


@dataclass(frozen=True)
class DenoiseTemporal(ParamFilter):
    """Average W with its neighbouring frames along the optical flow, where they agree: the
    temporal stage after a spatial denoiser (``denoise,denoise_temporal``).

    Colour space: display-encoded values, as ``denoise``'s classical methods.

    Each neighbour within ``radius_frames`` is warped onto the current frame with DIS optical
    flow (``cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_FAST)`` on 8-bit luma,
    downscaled to at most 480 px, of the frames prefiltered by a 1 px Gaussian; ``motion=none``:
    not warped), clamped per channel to the current frame's local mean +- one local standard
    deviation (3x3 pixels, as temporal anti-aliasing clamps its history), and counts, per
    pixel, with the weight ``exp(-m / (2 t^2))``: ``m`` is the mean over the channels of the
    squared difference of the prefiltered current frame and the prefiltered warped
    neighbour, and ``t = strength * 0.3 * sigma``, ``sigma`` the noise of the frame's raw W (its
    ``w`` guide, which the pipeline gives: the W before the chain), estimated as in ``denoise``
    (the noise a spatial denoiser before this filter leaves is a small part of it). On the raw
    W itself (the first filter of a chain, or no ``w`` guide) ``t = strength * 1.5 * sigma`` of
    its input; ``t = strength * noise_value`` when that is given. The current frame counts with
    weight 1.

    So after a spatial denoiser, what is left of the noise (different in every frame with
    Cycles' animated seed) is averaged where the flow found the same surface lit the same way,
    and a change of the light, an occlusion or a flow error is left alone (the weight) or
    limited to the current frame's own local range (the clamp): no ghosts. With a fixed seed
    every frame has the same noise, there is nothing to average and the result stays the
    spatial one. Windows stop at the ends of the sequence.

    The result is a weighted mean of the frames of the window, clipped to their per-channel
    finite range. Identity: ``strength=0`` or ``radius_frames=0``; also a frame without
    neighbours, and a W without measurable noise when ``noise_value=0``. Non-finite neighbour
    samples count with weight 0; a non-finite current pixel stays as it is.
    """

    name: ClassVar[str] = "denoise_temporal"
    colour_space: ClassVar[str] = "display-encoded"
    identity: ClassVar[str] = "strength=0 or radius_frames=0"

    radius_frames: int = param(1, "frames on each side of the current one", unit="frames", range=(0, 8))
    strength: float = param(1.0, "similarity threshold (multiplies the noise level)", unit="x", range=(0.0, 4.0))
    motion: str = param("flow", "motion compensation", choices=("flow", "none"))
    noise_value: float = param(
        0.0, "similarity threshold in display values (0 = from the raw W's noise)", unit="value", range=(0.0, 1.0)
    )

    def footprint(self, height: int, width: int) -> Footprint:
        if self.strength == 0.0 or self.radius_frames == 0:
            return Footprint()
        return whole_frame(
            self.name,
            "the optical flow is computed on the downscaled whole frame, and "
            "the noise level and the clipping range are the whole frame's",
        )

    def _threshold(self, w: np.ndarray, d: np.ndarray, ctx: FrameContext) -> float:
        if self.noise_value:
            return self.strength * self.noise_value
        raw = ctx.guides.get("w")
        if raw is None or np.shape(raw) != w.shape or np.array_equal(raw, w, equal_nan=True):
            return self.strength * _RAW_GAIN * noise_sigma(d)
        return self.strength * _AFTER_GAIN * noise_sigma(display_finite(np.asarray(raw, dtype=np.float32), ctx)[0])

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
        d, bad = display_finite(w, ctx)
        t = self._threshold(w, d, ctx)
        if t == 0.0:
            return w.copy()
        ref = prefilter(d)
        lo_local, hi_local = _local_range(d)
        num = d.astype(np.float32, copy=True)
        den = np.ones_like(d[:, :, :1])
        for nb in others:
            nd = colour.to_display(nb, ctx).astype(np.float32, copy=False)
            ok = np.isfinite(nd)
            finite = bool(ok.all())
            if not finite:
                nd = np.where(ok, nd, d)
            near = prefilter(nd)
            maps = _flow_maps(ref, near) if self.motion == "flow" else None
            if maps is not None:
                nd = _warp(nd, maps)
                near = prefilter(nd)  # cheaper than a second warp
                if not finite:
                    ok = _warp(ok.astype(np.float32), maps) > 0.999
            diff = near - ref
            diff *= diff
            m = diff[:, :, :1].copy()  # mean over the channels, without a strided reduction
            for c in range(1, diff.shape[2]):
                m += diff[:, :, c : c + 1]
            wt = np.exp(m * np.float32(-0.5 / (t * t * diff.shape[2])))
            if not finite:
                wt = wt * ok.all(axis=2, keepdims=True)
            num += wt * np.clip(nd, lo_local, hi_local)
            den += wt
        lo, hi = finite_range([w, *others])
        return bounded(colour.from_display(num / den, ctx), w, bad, lo, hi)


def denoise_temporal(
    w: np.ndarray,
    radius_frames: int = 1,
    strength: float = 1.0,
    motion: str = "flow",
    noise_value: float = 0.0,
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`DenoiseTemporal` (needs ``ctx.neighbours`` to do anything)."""
    return DenoiseTemporal(radius_frames, strength, motion, noise_value)(w, ctx)
