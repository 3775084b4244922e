"""Temporal smoothing of W over a centred window of frames, optionally motion-compensated."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._flow import flow_field, flow_luma, sample_along
from .base import Footprint, FrameContext, whole_frame
from .params import ParamFilter, param


def warp_to(
    current: np.ndarray, other: np.ndarray, ctx: FrameContext, *, current_luma: np.ndarray | None = None
) -> np.ndarray:
    """``other`` warped onto ``current`` with DIS optical flow (computed on small 8-bit luma).

    The flow goes from the current frame to the other one, so that ``current(x)`` matches
    ``other(x + flow(x))``; ``cv2.remap`` then samples ``other`` there (bilinear, replicated
    borders). Luma of both frames is stretched by their joint range before going to 8 bits.
    ``current_luma`` is ``flow_luma(current, ctx)`` when the caller has it already.
    """
    flow = flow_field(current, other, ctx, current_luma=current_luma)
    if flow is None:
        return other
    return sample_along(other, flow)


@dataclass(frozen=True)
class Temporal(ParamFilter):
    """Smooth W over time with a centred window of ``2*radius_frames+1`` frames.

    Colour space: the blend space as it is (a weighted mean or median of W values).

    ``ctx.neighbours`` gives W of the neighbouring frames (after the preceding filters) for the
    offsets that exist; missing offsets (sequence ends) are left out and the weights
    renormalised over the present ones. Offset 0 is always ``w`` itself. Kinds: ``gaussian``
    (weights ``exp(-o^2 / (2 sigma_frames^2))``, ``sigma_frames=0`` meaning ``radius_frames/2``),
    ``box`` (equal weights), ``median`` (per-pixel, per-channel median). ``motion=flow`` first
    warps each neighbour onto the current frame with DIS optical flow computed on 8-bit luma
    downscaled to at most 480 px (``cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_FAST)``,
    ``cv2.remap``), which removes the ghosting of moving content.

    Identity: ``radius_frames=0``; also any constant sequence and a frame without neighbours.
    Non-finite neighbour samples are left out of the mean (replaced by the current value for
    the median); a non-finite current pixel stays as it is. Neighbour-wise only: finite
    inputs stay finite.
    """

    name: ClassVar[str] = "temporal"
    colour_space: ClassVar[str] = "the blend space as it is (linear or display)"
    identity: ClassVar[str] = "radius_frames=0"

    radius_frames: int = param(2, "frames on each side of the current one", unit="frames", range=(0, 12))
    kind: str = param("gaussian", "temporal kernel", choices=("gaussian", "box", "median"))
    motion: str = param("none", "motion compensation", choices=("none", "flow"))
    sigma_frames: float = param(0.0, "Gaussian sigma (0 = radius_frames/2)", unit="frames", range=(0.0, 24.0))

    def footprint(self, height: int, width: int) -> Footprint:
        """Pixel by pixel across frames (no halo): bit-identical on finite frames, within
        float32 rounding (1e-6) where non-finite values elsewhere in the frame change how the
        weights are normalised. ``motion=flow``: whole-frame (the flow is computed on the
        downscaled whole frame)."""
        if self.motion == "flow" and self.radius_frames:
            return whole_frame(self.name, "motion=flow: the optical flow is computed on the whole frame, downscaled")
        return Footprint()

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        r = self.radius_frames
        if r == 0:
            return w.copy()
        samples: list[tuple[int, np.ndarray]] = [(0, w)]
        current_luma = flow_luma(w, ctx) if self.motion == "flow" else None
        for off, nb in ctx.neighbour_frames(self.name, w, r):
            if self.motion == "flow":
                nb = warp_to(w, nb, ctx, current_luma=current_luma)
            samples.append((off, nb))
        if len(samples) == 1:
            return w.copy()
        cur_ok = np.isfinite(w)
        if self.kind == "median":
            stack = np.stack([np.where(np.isfinite(s), s, w) if o else s for o, s in samples], axis=0)
            out = np.median(stack, axis=0)
            return np.where(cur_ok, out, w)
        sigma = self.sigma_frames or r / 2.0
        num = np.zeros(w.shape, dtype=np.float32)
        den_all = 0.0  # weight of the samples that are finite everywhere
        den = None  # per-pixel weights, only once a sample has non-finite values
        for off, s in samples:
            wt = float(np.exp(-(off * off) / (2.0 * sigma * sigma))) if self.kind == "gaussian" else 1.0
            ok = np.isfinite(s)
            if ok.all():
                num += s * np.float32(wt)
                den_all += wt
            else:
                num += np.where(ok, s, np.float32(0)) * np.float32(wt)
                den = ok * np.float32(wt) if den is None else den + ok * np.float32(wt)
        if den is None:
            out = num * np.float32(1.0 / den_all)
            return out if cur_ok.all() else np.where(cur_ok, out, w)
        den += np.float32(den_all)
        out = num / np.where(den > 0, den, np.float32(1))
        return np.where(cur_ok, out, w)

    # ``radius_frames`` is a field here; it overrides the base class property.


def temporal(
    w: np.ndarray,
    radius_frames: int = 2,
    kind: str = "gaussian",
    motion: str = "none",
    sigma_frames: float = 0.0,
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Temporal` (needs ``ctx.neighbours`` to do anything)."""
    return Temporal(radius_frames, kind, motion, sigma_frames)(w, ctx)
