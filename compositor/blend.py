"""The barycentric blend ``C = T1 * W + T0 * (1 - W)``, computed as ``T0 + W * (T1 - T0)``."""

from __future__ import annotations

import numpy as np


def composite(
    t0: np.ndarray, t1: np.ndarray, w: np.ndarray, *, out: np.ndarray | None = None
) -> np.ndarray:
    """Blend two images with per-pixel, per-channel weights.

    Parameters
    ----------
    t0, t1 : float32 arrays ``H x W x C``
        The images given at ``W = 0`` and ``W = 1``.
    w : float32 array ``H x W x C`` or ``H x W x 1``
        The weights; a single channel applies to every channel of ``t0``/``t1``. Values are
        used as given: clamping is the caller's choice (values outside [0, 1] extrapolate).
    out : float32 array, optional
        Where to write the result; may be ``t0`` itself (the blend is then done in place).

    Returns
    -------
    float32 array ``H x W x C``. NaN or Inf in any input propagates to the pixels it touches.
    """
    if t0.shape != t1.shape:
        raise ValueError(f"T0 and T1 differ in shape: {t0.shape} vs {t1.shape}")
    if t0.ndim != 3 or w.ndim != 3 or w.shape[:2] != t0.shape[:2] or w.shape[2] not in (1, t0.shape[2]):
        raise ValueError(f"W of shape {w.shape} does not fit images of shape {t0.shape}")
    for name, a in (("t0", t0), ("t1", t1), ("w", w)):
        if a.dtype != np.float32:
            raise TypeError(f"{name} must be float32, got {a.dtype}")
    if out is None:
        out = np.empty_like(t0)
    elif out.shape != t0.shape or out.dtype != np.float32:
        raise ValueError(f"out must be float32 of shape {t0.shape}")
    with np.errstate(over="ignore", invalid="ignore"):
        return _blend(t0, t1, w, out)


def _blend(t0: np.ndarray, t1: np.ndarray, w: np.ndarray, out: np.ndarray) -> np.ndarray:
    # Three in-place passes and no temporary: out = t1 - t0; out *= w; out += t0.
    # Where out is t0 or w, those are still needed after the first pass: keep the difference apart.
    if out is t0 or out is w:
        diff = np.subtract(t1, t0)
        np.multiply(diff, w, out=diff)
        np.add(t0, diff, out=out)
        return out
    np.subtract(t1, t0, out=out)
    np.multiply(out, w, out=out)
    np.add(out, t0, out=out)
    return out
