"""The barycentric blend ``C = T1 * W + T0 * (1 - W)``, computed as ``T0 + W * (T1 - T0)``."""

from __future__ import annotations

import numpy as np


def composite(t0: np.ndarray, t1: np.ndarray, w: np.ndarray, *, out: np.ndarray | None = None) -> np.ndarray:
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
        for rows in _strips(t0):
            _blend_rows(t0[rows], t1[rows], w[rows], out[rows])
    return out


# Frames are blended in strips of rows small enough to stay in the CPU cache, so the three
# passes of the blend cost about one pass over memory.
_STRIP_BYTES = 1 << 19


def _strips(image: np.ndarray):
    h, width, c = image.shape
    step = max(1, _STRIP_BYTES // max(1, width * c * 4))
    for y in range(0, h, step):
        yield slice(y, min(h, y + step))


def _blend_rows(t0: np.ndarray, t1: np.ndarray, w: np.ndarray, out: np.ndarray) -> None:
    # The difference goes to its own buffer: out may be t0, t1 or w themselves.
    diff = np.subtract(t1, t0)
    np.multiply(diff, w, out=diff)
    np.add(t0, diff, out=out)


def blend_weights(
    w: np.ndarray, *, clamp: bool, alpha_weight: bool, finite: bool = False, bounded: bool = False
) -> np.ndarray:
    """The weights the pipeline blends with: W clamped to [0, 1] (NaN as 0, +/-Inf to the
    bounds) unless ``clamp`` is False, plus, with ``alpha_weight``, a last channel holding the
    mean of W's channels (the weight of alpha). ``finite`` promises that W holds no NaN/Inf
    (as the loader leaves it), ``bounded`` that it is finite and in [0, 1] already (as decoded
    from integer codes): W is then clamped in one pass, or used as it is, without a copy."""
    with np.errstate(over="ignore", invalid="ignore"):
        if bounded or (finite and not clamp):
            weights = w
        elif finite:
            weights = np.clip(w, np.float32(0.0), np.float32(1.0))
        elif clamp:
            weights = np.fmax(w, np.float32(0.0))
            np.fmin(weights, np.float32(1.0), out=weights)
        else:
            weights = np.nan_to_num(w, nan=0.0, posinf=1.0, neginf=0.0)
    channels = w.shape[2]
    if not (alpha_weight and channels > 1):
        return weights
    import cv2

    if channels != 3:
        return np.concatenate([weights, weights.mean(axis=2, keepdims=True, dtype=np.float32)], axis=2)
    # OpenCV's channel operations are several times faster than numpy's strided ones here.
    spread = cv2.cvtColor(weights, cv2.COLOR_RGB2RGBA)
    mean = cv2.transform(weights, np.full((1, 3), 1.0 / 3.0, np.float32))
    cv2.mixChannels([mean], [spread], [0, 3])
    return spread
