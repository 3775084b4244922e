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

#: The similarity threshold of a warped neighbour, as a multiple of the noise sigma.
_TEMPORAL_GAIN = 1.5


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

    Colour space: display-encoded values, as :class:`~filters.denoise.Denoise`.

    Each neighbour within ``radius_frames`` is warped onto the current frame with DIS optical
    flow (``cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_FAST)`` on 8-bit luma,
    downscaled to at most 480 px, of the frames prefiltered by a 1 px Gaussian so that the
    flow follows the picture rather than the grain; ``motion=none``: not warped). A warped
    neighbour counts, per pixel, with the weight ``exp(-m / (2 t^2))``, where ``m`` is the
    mean over the channels of the squared difference of the prefiltered current frame and
    the prefiltered warped neighbour, and ``t = 1.5 * strength * sigma`` (``sigma`` is
    ``noise_value``, or estimated on the current frame as in ``denoise``). The current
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
        d, bad = display_finite(w, ctx)
        t = self.strength * (self.noise_value or _TEMPORAL_GAIN * noise_sigma(d))
        if t == 0.0:
            return w.copy()
        ref = prefilter(d)
        num = d.astype(np.float32, copy=True)
        den = np.ones_like(d)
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
                wt = wt * ok
            num += wt * nd
            den += wt
        lo, hi = finite_range([w, *others])
        return bounded(colour.from_display(num / den, ctx), w, bad, lo, hi)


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
