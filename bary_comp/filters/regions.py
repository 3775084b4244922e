"""Region abstraction: W flattened into washes over superpixels of a guide image (T1)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import colour
from .base import Footprint, FrameContext, whole_frame
from .errors import FilterError
from .params import ParamFilter, param

#: Superpixels are found on the guide downscaled so that its longer side is at most this
#: (area averages), then scaled back up (nearest): SLIC on a full 1080p frame takes seconds.
SEGMENT_MAX_SIDE = 480


def region_labels(guide: np.ndarray, method: str, regions: int, compactness: float) -> np.ndarray:
    """Superpixel labels (``H x W`` int64, 0..n-1) of a display-encoded guide in [0, 1].

    ``slic``: ``skimage.segmentation.slic(g, n_segments=regions, compactness=compactness,
    start_label=0, channel_axis=-1)`` (on CIELAB for a three-channel guide);
    ``felzenszwalb``: ``skimage.segmentation.felzenszwalb(g, scale=100 * compactness,
    sigma=0.5, min_size=pixels // (2 * regions), channel_axis=-1)``. Both on the guide reduced
    to at most 480 px on its longer side.
    """
    import cv2
    from skimage import segmentation

    h, w = guide.shape[:2]
    scale = min(1.0, SEGMENT_MAX_SIDE / max(h, w))
    small = guide
    if scale < 1.0:
        size = (max(1, int(round(w * scale))), max(1, int(round(h * scale))))
        small = cv2.resize(np.ascontiguousarray(guide), size, interpolation=cv2.INTER_AREA)
        small = small[:, :, None] if small.ndim == 2 else small
    small = np.ascontiguousarray(small, dtype=np.float64)
    if method == "slic":
        labels = segmentation.slic(
            small,
            n_segments=regions,
            compactness=compactness,
            start_label=0,
            channel_axis=-1,
            convert2lab=small.shape[2] == 3,
        )
    else:
        labels = segmentation.felzenszwalb(
            small,
            scale=100.0 * compactness,
            sigma=0.5,
            min_size=max(1, small.shape[0] * small.shape[1] // (2 * regions)),
            channel_axis=-1,
        )
    labels = labels.astype(np.int32)
    if labels.shape != (h, w):
        labels = cv2.resize(labels, (w, h), interpolation=cv2.INTER_NEAREST_EXACT)
    return labels.astype(np.int64)


@dataclass(frozen=True)
class Regions(ParamFilter):
    """Flatten W into washes: each superpixel of the guide takes the mean of W over it.

    Superpixels of ``ctx.guides[guide]`` (T1 by default: the lit painting's strokes; W itself
    when the frame has no such guide and ``guide=w``), display-encoded and clipped to [0, 1],
    from :func:`region_labels`. Per channel, W becomes ``(1 - amount) * W + amount * mean``,
    the mean over the region of the finite values of W (in the blend space as it is, so the
    average amount of T1 in each region is kept). Superpixels are found on each frame anew.

    Colour space: the blend space as it is (linear or display). Identity: ``amount=0``; also
    a W that is constant in every region. Non-finite pixels keep their value and are left out
    of the means (a region without finite values keeps its values).
    """

    name: ClassVar[str] = "regions"
    colour_space: ClassVar[str] = "the blend space as it is (linear or display)"
    identity: ClassVar[str] = "amount=0"

    method: str = param("slic", "superpixel method (scikit-image)", choices=("slic", "felzenszwalb"))
    regions: int = param(400, "number of regions sought", unit="regions", range=(2, 10000))
    compactness: float = param(10.0, "slic: shape regularity; felzenszwalb: scale / 100", unit="x", range=(0.01, 100.0))
    guide: str = param("t1", "image whose superpixels are used", choices=("t1", "t0", "w"))
    amount: float = param(1.0, "flattening (0 = W unchanged)", unit="fraction", range=(0.0, 1.0))

    def footprint(self, height: int, width: int) -> Footprint:
        if self.amount == 0.0:
            return Footprint()
        return whole_frame(
            self.name,
            "superpixels are found on the whole guide frame, downscaled, "
            "and each region's mean is taken over the whole region",
        )

    def _guide(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        try:
            g = ctx.guides[self.guide]
        except KeyError:
            if self.guide != "w":
                raise FilterError(
                    f"regions: guide={self.guide} needs the pipeline's {self.guide!r} guide image, but this "
                    f"frame has none (guides given: {sorted(ctx.guides) or 'none'}); use guide=w"
                ) from None
            g = w
        g = np.asarray(g)
        g = g[:, :, None] if g.ndim == 2 else g
        if g.ndim != 3 or g.shape[:2] != w.shape[:2] or g.dtype.kind != "f":
            raise FilterError(
                f"regions: guide {self.guide!r} must be a float image of W's size {w.shape[:2]}, "
                f"got shape {g.shape} and dtype {g.dtype}"
            )
        g = g[:, :, :3] if g.shape[2] >= 3 else g[:, :, :1]
        d = colour.to_display(g.astype(np.float32, copy=False), ctx)
        return np.clip(np.nan_to_num(d, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0)

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        if self.amount == 0.0:
            return w.copy()
        labels = region_labels(self._guide(w, ctx), self.method, self.regions, self.compactness).ravel()
        n = int(labels.max()) + 1
        out = np.empty(w.shape, np.float32)
        for c in range(w.shape[2]):
            v = w[:, :, c].ravel()
            ok = np.isfinite(v)
            total = np.bincount(labels, weights=np.where(ok, v, 0.0), minlength=n)
            count = np.bincount(labels, weights=ok, minlength=n)
            mean = np.where(count > 0, total / np.maximum(count, 1), np.nan).astype(np.float32)
            flat = mean[labels]
            a = np.float32(self.amount)
            mixed = flat if self.amount == 1.0 else (np.float32(1) - a) * v + a * flat
            out[:, :, c] = np.where(ok & np.isfinite(flat), mixed, v).reshape(w.shape[:2])
        return out


def regions(
    w: np.ndarray,
    method: str = "slic",
    regions: int = 400,
    compactness: float = 10.0,
    guide: str = "t1",
    amount: float = 1.0,
    *,
    ctx: FrameContext | None = None,
) -> np.ndarray:
    """Function form of :class:`Regions`."""
    return Regions(method, regions, compactness, guide, amount)(w, ctx)
