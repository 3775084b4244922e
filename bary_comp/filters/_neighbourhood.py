"""Helpers of the neighbourhood (spatial) filters: OpenCV calls and non-finite handling.

Non-finite policy of every neighbourhood filter: a NaN/Inf pixel keeps its own value in the
output but does not spread: for the neighbours it counts as absent (Gaussian/box blur, by
normalised convolution) or as the mean of the finite values of its channel (the other
kinds). So finite inputs stay finite.
"""

from __future__ import annotations

import numpy as np


def as3d(x: np.ndarray) -> np.ndarray:
    """OpenCV drops a trailing single channel; put it back."""
    return x[:, :, None] if x.ndim == 2 else x


def nonfinite_mask(x: np.ndarray) -> np.ndarray | None:
    bad = ~np.isfinite(x)
    return bad if bad.any() else None


def fill_nonfinite(x: np.ndarray, bad: np.ndarray | None) -> np.ndarray:
    """``x`` with its non-finite values replaced by the finite mean of their channel (or 0)."""
    if bad is None:
        return x
    out = np.array(x, dtype=np.float32)
    for c in range(x.shape[2]):
        ok = ~bad[..., c]
        mean = float(x[..., c][ok].mean(dtype=np.float64)) if ok.any() else 0.0
        out[..., c][bad[..., c]] = mean
    return out


def restore_nonfinite(out: np.ndarray, orig: np.ndarray, bad: np.ndarray | None) -> np.ndarray:
    """Put the original non-finite values back at their own pixels."""
    if bad is None:
        return out
    out = np.array(out, dtype=np.float32)
    out[bad] = orig[bad]
    return out
