"""What the denoise filters share: W display-encoded without its non-finite values, the range
of a window of frames, the clip back into it, and the prefilter that images are compared on."""

from __future__ import annotations

import numpy as np

from . import colour
from ._neighbourhood import as3d, fill_nonfinite, nonfinite_mask, restore_nonfinite
from .base import FrameContext

#: Gaussian prefilter (px) of the images that are compared (and flow is computed on).
PREFILTER_PX = 1.0


def display_finite(w: np.ndarray, ctx: FrameContext) -> tuple[np.ndarray, np.ndarray | None]:
    """W display-encoded with its non-finite values filled (and where they were)."""
    d = colour.to_display(w, ctx)
    bad = nonfinite_mask(d)
    return np.ascontiguousarray(fill_nonfinite(d, bad), dtype=np.float32), bad


def finite_range(images: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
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


def bounded(out: np.ndarray, w: np.ndarray, bad: np.ndarray | None, lo, hi) -> np.ndarray:
    """``out`` clipped to [lo, hi] per channel, the non-finite pixels of ``w`` restored."""
    out = np.clip(out, lo, hi).astype(np.float32, copy=False)
    return restore_nonfinite(out, w, bad)


def prefilter(d: np.ndarray, sigma_px: float = PREFILTER_PX) -> np.ndarray:
    import cv2

    return as3d(cv2.GaussianBlur(d, (0, 0), sigma_px, borderType=cv2.BORDER_REFLECT))
