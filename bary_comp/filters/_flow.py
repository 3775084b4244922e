"""Dense optical flow between two frames, and sampling an image along it.

A new DIS optical-flow engine for every flow (see :func:`dis_engine`), computed on small 8-bit
luma: the frames are downscaled so that their longer side is at most ``FLOW_MAX_SIDE``.
OpenCV is imported on first use, like every filter's, so that listing filters starts fast.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import colour
from .base import FrameContext

#: Optical flow is computed on 8-bit luma downscaled so that its longer side is at most this.
FLOW_MAX_SIDE = 480


def dis_engine():
    """A new DIS optical-flow object (fast preset) for one flow. Not one per thread, reused:
    OpenCV's DIS keeps state from its last call, and the flow of the same pair then differs
    (on 53x37 frames, 199 times in 200 after other pairs), so a frame's flow would depend on
    which frames its thread happened to compute before. Making one costs about 13 us."""
    import cv2

    return cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_FAST)


@lru_cache(maxsize=4)
def pixel_grid(h: int, w: int, row0: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Read-only x and y pixel coordinates of an ``h x w`` frame (float32), or of its band of
    ``h`` rows from frame row ``row0``."""
    gx, gy = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(row0, row0 + h, dtype=np.float32))
    gx.flags.writeable = False
    gy.flags.writeable = False
    return gx, gy


def flow_size(h: int, w: int) -> tuple[int, int]:
    """``(width, height)`` the flow of an ``h x w`` frame is computed at."""
    scale = min(1.0, FLOW_MAX_SIDE / max(h, w))
    return max(8, int(round(w * scale))), max(8, int(round(h * scale)))


def flow_luma(x: np.ndarray, ctx: FrameContext) -> np.ndarray:
    """The small display-encoded luma that the optical flow of ``x`` is computed on.

    Downscaled first (area averages), so that only a few hundred thousand pixels go through
    the display encoding."""
    import cv2

    size = flow_size(*x.shape[:2])
    if size != (x.shape[1], x.shape[0]):
        x = cv2.resize(np.ascontiguousarray(x), size, interpolation=cv2.INTER_AREA)
        x = x[:, :, None] if x.ndim == 2 else x
    y = colour.luma(colour.to_display(x, ctx))
    return np.nan_to_num(y, nan=0.0, posinf=1.0, neginf=0.0).astype(np.float32, copy=False)


def flow_of_lumas(a: np.ndarray, b: np.ndarray, h: int, w: int) -> np.ndarray | None:
    """Full-resolution flow (``h x w x 2``) from small luma ``a`` to ``b`` (both at
    :func:`flow_size`), stretched by their joint range before going to 8 bits; None when both
    are flat (no range to follow: the flow is zero)."""
    import cv2

    size = flow_size(h, w)
    lo = min(float(a.min()), float(b.min()))
    hi = max(float(a.max()), float(b.max()))
    if not hi - lo > 1e-6:
        return None
    k = np.float32(255.0 / (hi - lo))
    a8 = np.rint((a - np.float32(lo)) * k).astype(np.uint8)
    b8 = np.rint((b - np.float32(lo)) * k).astype(np.uint8)
    flow = dis_engine().calc(a8, b8, None)
    flow *= np.array([w / size[0], h / size[1]], dtype=np.float32)
    return cv2.resize(flow, (w, h), interpolation=cv2.INTER_LINEAR)


def flow_field(
    current: np.ndarray, other: np.ndarray, ctx: FrameContext, *, current_luma: np.ndarray | None = None
) -> np.ndarray | None:
    """Full-resolution flow ``F`` (``H x W x 2`` float32, x then y) with ``current(p) ~ other(p + F(p))``.

    DIS optical flow on :func:`flow_luma` of both frames (``current_luma`` when the caller has
    it already); None when both frames are flat.
    """
    h, w = current.shape[:2]
    a = flow_luma(current, ctx) if current_luma is None else current_luma
    return flow_of_lumas(a, flow_luma(other, ctx), h, w)


def sample_along(image: np.ndarray, flow: np.ndarray, *, nearest: bool = False) -> np.ndarray:
    """``image(p + flow(p))`` (``cv2.remap``, bilinear or nearest, replicated borders)."""
    import cv2

    h, w = flow.shape[:2]
    gx, gy = pixel_grid(h, w)
    map_x = gx + flow[..., 0]
    map_y = gy + flow[..., 1]
    mode = cv2.INTER_NEAREST if nearest else cv2.INTER_LINEAR
    out = cv2.remap(np.ascontiguousarray(image, dtype=np.float32), map_x, map_y, mode, borderMode=cv2.BORDER_REPLICATE)
    return out[:, :, None] if out.ndim == 2 and image.ndim == 3 else out
