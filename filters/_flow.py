"""Dense optical flow between two W frames, and sampling an image along it."""

from __future__ import annotations

import numpy as np

from .base import FrameContext


def flow_field(current: np.ndarray, other: np.ndarray, ctx: FrameContext, *,
               current_luma: np.ndarray | None = None) -> np.ndarray | None:
    """Full-resolution flow ``F`` (``H x W x 2`` float32, x then y) with ``current(p) ~ other(p + F(p))``.

    DIS optical flow on small 8-bit luma (see :func:`filters.temporal.flow_luma`), the luma of
    both frames stretched by their joint range, then scaled and resized to the frame.
    None when both frames are flat (no range to follow: the flow is zero).
    """
    import cv2

    from .temporal import _dis, _flow_size, flow_luma

    h, w = current.shape[:2]
    size = _flow_size(h, w)
    a = flow_luma(current, ctx) if current_luma is None else current_luma
    b = flow_luma(other, ctx)
    lo = min(float(a.min()), float(b.min()))
    hi = max(float(a.max()), float(b.max()))
    if not hi - lo > 1e-6:
        return None
    k = np.float32(255.0 / (hi - lo))
    a8 = np.rint((a - np.float32(lo)) * k).astype(np.uint8)
    b8 = np.rint((b - np.float32(lo)) * k).astype(np.uint8)
    flow = _dis().calc(a8, b8, None)
    flow *= np.array([w / size[0], h / size[1]], dtype=np.float32)
    return cv2.resize(flow, (w, h), interpolation=cv2.INTER_LINEAR)


def sample_along(image: np.ndarray, flow: np.ndarray, *, nearest: bool = False) -> np.ndarray:
    """``image(p + flow(p))`` (``cv2.remap``, bilinear or nearest, replicated borders)."""
    import cv2

    from .temporal import _grid

    h, w = flow.shape[:2]
    gx, gy = _grid(h, w)
    map_x = gx + flow[..., 0]
    map_y = gy + flow[..., 1]
    mode = cv2.INTER_NEAREST if nearest else cv2.INTER_LINEAR
    out = cv2.remap(np.ascontiguousarray(image, dtype=np.float32), map_x, map_y, mode,
                    borderMode=cv2.BORDER_REPLICATE)
    return out[:, :, None] if out.ndim == 2 and image.ndim == 3 else out
