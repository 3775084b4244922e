"""A deterministic, tileable blue-noise threshold mask (void-and-cluster, computed once)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

_SIGMA = 1.5
_SEED = 0x5EED


@lru_cache(maxsize=4)
def blue_noise_mask(size: int = 64) -> np.ndarray:
    """``size x size`` float32 thresholds ``(rank + 0.5) / size**2``: every rank exactly once.

    Ulichney's void-and-cluster method with a toroidal Gaussian energy (sigma 1.5 px), so the
    mask tiles seamlessly. The initial pattern comes from a fixed seed: the mask is the same on
    every run and machine. About 0.1 s for 64 x 64, then cached. The returned array is
    read-only.
    """
    n = size * size
    d = np.minimum(np.arange(size), size - np.arange(size)).astype(np.float64)
    k1 = np.exp(-(d * d) / (2 * _SIGMA * _SIGMA))
    kernel = np.outer(k1, k1)
    tiled = np.tile(kernel, (2, 2))  # tiled[size-y:2size-y, size-x:2size-x] = kernel rolled by (y, x)

    def bump(e: np.ndarray, idx: int, sign: float) -> None:
        y, x = divmod(int(idx), size)
        e += sign * tiled[size - y : 2 * size - y, size - x : 2 * size - x]

    rng = np.random.default_rng(_SEED)
    ones = n // 10
    pattern = np.zeros((size, size), dtype=bool)
    pattern.flat[rng.choice(n, ones, replace=False)] = True
    energy = np.real(np.fft.ifft2(np.fft.fft2(pattern) * np.fft.fft2(kernel)))

    # Phase 0: move the tightest cluster into the largest void until that changes nothing.
    for _ in range(10 * n):
        c = int(np.argmax(np.where(pattern, energy, -np.inf)))
        pattern.flat[c] = False
        bump(energy, c, -1.0)
        v = int(np.argmin(np.where(pattern, np.inf, energy)))
        pattern.flat[v] = True
        bump(energy, v, 1.0)
        if v == c:
            break

    rank = np.empty(n, dtype=np.int64)
    # Phase 1: rank the initial points by removing tightest clusters.
    p, e = pattern.copy(), energy.copy()
    for r in range(ones - 1, -1, -1):
        c = int(np.argmax(np.where(p, e, -np.inf)))
        p.flat[c] = False
        bump(e, c, -1.0)
        rank[c] = r
    # Phases 2 and 3: fill the largest voids (with a linear energy, the tightest cluster of
    # zeros in phase 3 is the same pixel as the largest void of ones).
    p, e = pattern.copy(), energy.copy()
    for r in range(ones, n):
        v = int(np.argmin(np.where(p, np.inf, e)))
        p.flat[v] = True
        bump(e, v, 1.0)
        rank[v] = r
    mask = ((rank + 0.5) / n).reshape(size, size).astype(np.float32)
    mask.flags.writeable = False
    return mask
