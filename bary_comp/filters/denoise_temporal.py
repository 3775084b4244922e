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
from .params import ParamFilter, param

#: The similarity threshold of a warped neighbour, as a multiple of the noise of the raw W: on
#: the raw W itself, and after other filters (a spatial denoiser), which leave little noise.
_RAW_GAIN = 1.5
_AFTER_GAIN = 0.3
#: A warped neighbour is clamped to the current frame's local mean +- this many local standard
#: deviations (over 3x3 pixels), per channel.
_CLAMP_STD = 1.0
_CLAMP_PX = 3
#: After a spatial denoiser (the raw W of every frame known), instead: the window (px) of the
#: local statistics of the raw W's residual noise and of the difference of the frames; the share
#: of the raw noise that differs between two frames that the spatial denoiser leaves (tuned on
#: the benchmark set: 0.03); the median local correlation of two frames' residual noise above
#: which they have the same noise (a fixed seed: nothing to average); a wider clamp.
_LOCAL_PX = 11
_LEFT_SHARE = 0.03
_SAME_NOISE_RHO = 0.5
_AFTER_CLAMP_STD = 2.5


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


def _local_range(d: np.ndarray, std: float = _CLAMP_STD) -> tuple[np.ndarray, np.ndarray]:
    """Per channel, the local mean -+ ``std`` local standard deviations over 3x3 pixels."""
    import cv2

    k = (_CLAMP_PX, _CLAMP_PX)
    mean = as3d(cv2.blur(d, k, borderType=cv2.BORDER_REFLECT))
    sq = as3d(cv2.blur(d * d, k, borderType=cv2.BORDER_REFLECT))
    spread = np.float32(std) * np.sqrt(np.maximum(sq - mean * mean, 0.0))
    return mean - spread, mean + spread


def _local_mean(x: np.ndarray) -> np.ndarray:
    """The mean over _LOCAL_PX x _LOCAL_PX pixels of a one-channel image (H x W x 1)."""
    import cv2

    return as3d(cv2.blur(x, (_LOCAL_PX, _LOCAL_PX), borderType=cv2.BORDER_REFLECT))


def _channel_sum(x: np.ndarray) -> np.ndarray:
    """Sum over the channels, H x W x 1 (without a strided reduction)."""
    out = x[:, :, :1].copy()
    for c in range(1, x.shape[2]):
        out += x[:, :, c : c + 1]
    return out


def _local_power(r: np.ndarray) -> np.ndarray:
    """The local mean over _LOCAL_PX x _LOCAL_PX pixels of ``r``'s square summed over the channels."""
    return _local_mean(_channel_sum(r * r))


def _raw_residual(raw, d: np.ndarray, ctx: FrameContext) -> np.ndarray | None:
    """The raw W (display-encoded) minus ``d``, its spatially denoised value: the raw noise
    (and what the denoiser took for it); None without a usable raw W."""
    if raw is None or np.shape(raw) != d.shape:
        return None
    return display_finite(np.asarray(raw, dtype=np.float32), ctx)[0] - d


def _mse_weight(
    rc: np.ndarray,
    pc: np.ndarray,
    nd: np.ndarray,
    near: np.ndarray,
    ref: np.ndarray,
    raw_n,
    maps,
    ctx: FrameContext,
    share: float,
) -> tuple[np.ndarray, np.ndarray] | None:
    """The weight (relative to the current frame's 1) and the values of one spatially denoised
    neighbour ``nd`` (display, prefiltered ``near``), from the residual noise of the raw Ws
    (``rc`` the current frame's, ``pc`` its :func:`_local_power`, ``raw_n`` the neighbour's raw
    W); None: leave it out.

    Per pixel, the mean of the current ``c`` and the neighbour ``n`` with ``n``'s share
    ``a = s^2 / E[(n - c)^2]`` (at most 1/2) has the least squared error when ``s^2`` is the
    variance of the error that differs between them (what averaging removes) and the rest of
    ``E[(n - c)^2] = 2 s^2 + bias^2`` is a change of the picture (light, occlusion, flow
    error). ``E[(n - c)^2]`` is measured locally; ``s^2`` is the share ``_LEFT_SHARE`` of the
    local power of the raw noise that differs between the two frames (``rc - rn``, at the same
    pixel: a renderer's seed pattern is the screen's), times ``1 - rho``, its local
    correlation. Frames whose noise is the same (median ``rho`` over the frame above
    ``_SAME_NOISE_RHO``: a fixed seed) are left out: their residual errors are the same, there
    is nothing to average, only the change of the light. The neighbour is warped along the
    flow, or not, per pixel whichever differs less from the current frame (a flow misled by a
    moving light)."""
    rn = _raw_residual(raw_n, nd, ctx)
    if rn is None:
        return None
    cross = _local_mean(_channel_sum(rc * rn))
    pn = _local_power(rn)
    live = (pc > 1e-8) & (pn > 1e-8)
    rho = cross / np.sqrt(np.maximum(pc * pn, 1e-20))
    # The median on every other row and column: a quarter of the cost, the same decision.
    sub = live[::2, ::2]
    if not sub.any() or float(np.median(rho[::2, ::2][sub])) > _SAME_NOISE_RHO:
        return None
    c = rc.shape[2]
    dr = rc - rn
    differing = _local_mean(_channel_sum(dr * dr)) * np.float32(1.0 / c)
    diff = near - ref
    change = _local_mean(_channel_sum(diff * diff)) * np.float32(1.0 / c)
    if maps is not None:
        warped = _warp(nd, maps)
        diff = prefilter(warped) - ref
        change_w = _local_mean(_channel_sum(diff * diff)) * np.float32(1.0 / c)
        nd = np.where(change_w <= change, warped, nd)
        change = np.minimum(change, change_w)
    a = np.minimum(np.float32(0.5), np.float32(0.5 * share) * differing / (change + np.float32(1e-12)))
    return a / (1 - a) * np.clip(1 - rho, 0.0, 1.0), nd


@dataclass(frozen=True)
class DenoiseTemporal(ParamFilter):
    """Average W with its neighbouring frames along the optical flow, where they agree: the
    temporal stage after a spatial denoiser (``denoise,denoise_temporal``).

    Colour space: display-encoded values, as ``denoise``'s classical methods.

    Each neighbour within ``radius_frames`` is warped onto the current frame with DIS optical
    flow (``cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_FAST)`` on 8-bit luma,
    downscaled to at most 480 px, of the frames prefiltered by a 1 px Gaussian; ``motion=none``:
    not warped), clamped per channel to the current frame's local mean +- k local standard
    deviations (3x3 pixels, as temporal anti-aliasing clamps its history), and counts, per
    pixel, with a weight; the current frame counts with weight 1.

    After a spatial denoiser (the pipeline gives every frame's raw W, the W before the chain, as
    its ``w`` guide): a neighbour whose residual noise (raw W minus its denoised W) correlates
    with the current frame's at the same pixels (median over the frame of the correlation over
    11x11 pixels above 0.5: a fixed seed, every frame has the same noise) counts with weight 0:
    there is nothing to average, only the change of the light. Otherwise the weight is the
    least-squares share ``a = s^2 / E[(n - c)^2]`` (at most 1/2, as weight ``a / (1 - a)``,
    times ``1 - rho``, the local correlation): ``E[(n - c)^2]`` the local (11x11) mean squared
    difference of the prefiltered neighbour and current frame, which a change of the light, an
    occlusion or a flow error makes large, and ``s^2 = strength^2 * 0.03`` times half the local
    mean square of the difference of the two frames' residual noise (what averaging removes: the
    share of the raw noise a spatial denoiser leaves, tuned on the benchmark set). Per pixel the
    neighbour is taken warped or not, whichever differs less (a moving light misleads the flow);
    k = 2.5.

    On the raw W itself (the first filter of a chain, no ``w`` guide, no neighbour's raw W, or
    ``noise_value`` given): the weight is ``exp(-m / (2 t^2))``, ``m`` the mean over the
    channels of the squared difference of the prefiltered current frame and the prefiltered
    warped neighbour, ``t = strength * 1.5 * sigma``, ``sigma`` the noise of its input estimated
    as in ``denoise`` (``t = strength * 0.3 * sigma`` of the raw W when only a neighbour's raw W
    is missing; ``t = strength * noise_value`` when that is given); k = 1.

    So after a spatial denoiser, what is left of the noise (different in every frame with
    Cycles' animated seed) is averaged where the flow found the same surface lit the same way,
    and a change of the light, an occlusion or a flow error is left alone (the weight) or
    limited to the current frame's own local range (the clamp): no ghosts. With a fixed seed
    the result is the spatial one. Windows stop at the ends of the sequence.

    The result is a weighted mean of the frames of the window, clipped to their per-channel
    finite range. Identity: ``strength=0`` or ``radius_frames=0``; also a frame without
    neighbours, a frame whose neighbours all have its noise, and on the raw W a W without
    measurable noise when ``noise_value=0``. Non-finite neighbour
    samples count with weight 0; a non-finite current pixel stays as it is.
    """

    name: ClassVar[str] = "denoise_temporal"
    colour_space: ClassVar[str] = "display-encoded"
    identity: ClassVar[str] = "strength=0 or radius_frames=0"

    radius_frames: int = param(1, "frames on each side of the current one", unit="frames", range=(0, 8))
    strength: float = param(
        1.0, "how much neighbours count (scales the noise share they may remove)", unit="x", range=(0.0, 4.0)
    )
    motion: str = param("flow", "motion compensation", choices=("flow", "none"))
    noise_value: float = param(
        0.0,
        "similarity threshold in display values, on the raw W's own rule (0 = the noise is measured)",
        unit="value",
        range=(0.0, 1.0),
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
        others = ctx.neighbour_frames(self.name, w, self.radius_frames)
        if not others:
            return w.copy()
        d, bad = display_finite(w, ctx)
        raw = ctx.guides.get("w") if not self.noise_value else None
        after = raw is not None and np.shape(raw) == w.shape and not np.array_equal(raw, w, equal_nan=True)
        after = after and all(off in ctx.neighbour_guides and "w" in ctx.neighbour_guides[off] for off, _ in others)
        rc = _raw_residual(raw, d, ctx) if after else None
        pc = _local_power(rc) if rc is not None else None  # the same for every neighbour
        # The similarity test's threshold only where it is used (its robust medians are most of
        # the cost of a frame).
        t = 0.0 if after else self._threshold(w, d, ctx)
        if not after and t == 0.0:
            return w.copy()
        ref = prefilter(d)
        lo_local, hi_local = _local_range(d, _AFTER_CLAMP_STD if after else _CLAMP_STD)
        num = d.astype(np.float32, copy=True)
        den = np.ones_like(d[:, :, :1])
        left_out = 0
        for off, nb in others:
            nd = colour.to_display(nb, ctx).astype(np.float32, copy=False)
            ok = np.isfinite(nd)
            finite = bool(ok.all())
            if not finite:
                nd = np.where(ok, nd, d)
            near = prefilter(nd)
            maps = _flow_maps(ref, near) if self.motion == "flow" else None
            if not finite and maps is not None:
                ok_warped = _warp(ok.astype(np.float32), maps) > 0.999
            if rc is not None and pc is not None:
                raw_n = ctx.neighbour_guides[off]["w"]
                got = _mse_weight(rc, pc, nd, near, ref, raw_n, maps, ctx, self.strength**2 * _LEFT_SHARE)
                if got is None:
                    left_out += 1
                    continue
                wt, nd = got
                if not finite and maps is not None:
                    ok = ok & ok_warped  # either may have been taken
            else:
                if maps is not None:
                    nd = _warp(nd, maps)
                    near = prefilter(nd)  # cheaper than a second warp
                    if not finite:
                        ok = ok_warped
                diff = near - ref
                m = _channel_sum(diff * diff)  # over the channels
                wt = np.exp(m * np.float32(-0.5 / (t * t * diff.shape[2])))
            if not finite:
                wt = wt * ok.all(axis=2, keepdims=True)
            num += wt * np.clip(nd, lo_local, hi_local)
            den += wt
        if left_out == len(others):
            return w.copy()  # every neighbour has the same noise: exactly the spatial result
        lo, hi = finite_range([w, *(nb for _, nb in others)])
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
