"""The classical denoisers' safeguard: their result mixed with the plain Gaussian that an
unbiased risk estimate (SURE) picks for the frame, more of the Gaussian where W has texture.

An edge-aware smoother either keeps a path tracer's noise or flattens W's own texture with it;
a plain Gaussian of the right width does neither badly. Each frame gets that Gaussian without
the reference: Stein's unbiased risk estimate of a linear filter ``G`` on a frame ``x`` with
pixel-independent noise of mean variance ``v`` is

    ``SURE(G) = mean((G x - x)^2) - v + 2 v g0``

(``g0`` the filter's centre weight). It needs the noise's variance only, not its law: a path
tracer's heavy tail (fireflies) enters through ``v``, which is the plain mean square of the
diagonal Haar detail (not a median: the fireflies are part of the noise the Gaussian spreads).
Cycles samples its pixel filter by importance (no sample is splat over two pixels), so its
noise is nearly independent between pixels: on the benchmark set the robust deviation of the
finest diagonal detail of the 2x2 block means is 1.0-1.25 times half that of the pixels
(the ratio white noise gives); W's own ratio is 1.0-1.33 on the smooth scenes' frames and
1.33-2.34 on a bump-mapped wall's.

That ratio, :func:`texture_ratio`, is the texture measure: the diagonal detail of the block
means against the pixels', robust (medians), ``1`` for white noise. Texture has more detail at
2-4 px than noise has, so the ratio rises with it. It gives

- the noise part of the finest detail, :func:`noise_part`: with noise of ratio
  :data:`WHITE_RATIO` and texture of ratio :data:`TEXTURE_SLOPE`, the share of the finest
  detail's energy that is noise. SURE's ``v`` is the mean square times that part (texture is in
  the finest detail too, and a ``v`` with it picks too wide a Gaussian);
- the texture share ``t = clip((ratio - TEXTURE_RATIO[0]) / (TEXTURE_RATIO[1] -
  TEXTURE_RATIO[0]), 0, 1)``, which moves the method's share ``a`` of the mix from
  :data:`SHARE` (no texture) to :data:`SHARE_WITH_TEXTURE` (lower where the frame is noisy:
  its texture is under the noise, and the Gaussian keeps it better), and lowers the level of
  some methods (:data:`LEVEL_WITH_TEXTURE`).

The mix ``a y + (1 - a) G x`` keeps most of what the method gains where it gains (smooth
surfaces, fireflies), and on texture lies between the method and the Gaussian, whose errors
are not the same: on the tune scenes it beats both there, by a little (not on every report
case: docs/benchmarks.md).

Chosen on the ``tune`` part of ``benchmarks/denoise_set.py``; docs/benchmarks.md reports them
on the other scenes.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ._neighbourhood import as3d
from .denoise_level import MAD_TO_SIGMA

#: The Gaussians (px) SURE chooses from: the issue's range of plain blurs.
SURE_PX = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
#: :func:`texture_ratio` of white noise's 2x2 block means with the mild correlation and
#: unevenness of a render's noise (1.0-1.25 on smooth renders).
WHITE_RATIO = 1.15
#: The texture ratios at which the texture share is 0 and 1.
TEXTURE_RATIO = (1.3, 1.4)
#: The finest diagonal detail of W's texture over that of its 2x2 block means (the same
#: normalisation as :func:`texture_ratio`): texture has more detail at 2-4 px than at 1 px
#: (a bump-mapped wall's reference: 2.8).
TEXTURE_SLOPE = 2.8
#: Per method, the share of the method's result in the mix without texture.
SHARE = {"guided": 0.7, "bilateral": 0.6, "nlmeans": 0.6, "tv": 0.7, "wavelet": 0.6}
#: Per method, the share with texture: ``(at NOISY_SIGMA[1] and above, at NOISY_SIGMA[0] and
#: below)``; a noisy frame's texture is under its noise, and the Gaussian keeps it better.
SHARE_WITH_TEXTURE = {
    "guided": (0.3, 0.8),
    "bilateral": (0.2, 0.7),
    "nlmeans": (0.3, 0.7),
    "tv": (0.3, 0.8),
    "wavelet": (0.2, 0.8),
}
#: The robust noise deviations (display-encoded) between which the share with texture moves.
NOISY_SIGMA = (0.02, 0.04)
#: The guided filter's largest edge (display-encoded): its regulariser is ``edge^2``, and an
#: edge near the range of W makes it a box mean of its window (on a render with fireflies whose
#: robust deviation is 0.07-0.18, where the plain level is 0.7-1.7).
LEVEL_CAP = {"guided": 0.6}
#: Per method, the factor of the level with texture (1 without).
LEVEL_WITH_TEXTURE = {"guided": 0.5, "bilateral": 1.0, "nlmeans": 1.0, "tv": 0.7, "wavelet": 0.7}


def _diagonal(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The diagonal Haar detail ``(a - b - c + e) / 2`` and the mean of each 2x2 block."""
    h, w = (x.shape[0] // 2) * 2, (x.shape[1] // 2) * 2
    a, b, c, e = x[0:h:2, 0:w:2], x[0:h:2, 1:w:2], x[1:h:2, 0:w:2], x[1:h:2, 1:w:2]
    return (a - b - c + e) / 2.0, (a + b + c + e) / 4.0


def _mean_square(x: np.ndarray) -> float:
    # Float32 squares, numpy's pairwise sum (relative error ~1e-6): a float64 copy of a 1080p
    # frame costs 5 times as much, eight times per frame.
    return float(np.sum(x * x, dtype=np.float32)) / x.size


def _robust(x: np.ndarray) -> float:
    c = x.shape[2]
    return float(np.mean(np.median(np.abs(x).reshape(-1, c), axis=0)) / MAD_TO_SIGMA)


def texture_ratio(d: np.ndarray) -> float:
    """Robust deviation of the diagonal Haar detail of the 2x2 block means of ``d`` (finite
    ``H x W x C``) over half that of ``d``'s own: 1 for white noise, above 1 with texture at
    2-4 px; 1 for an image smaller than 4x4 or without detail."""
    if d.shape[0] < 4 or d.shape[1] < 4:
        return 1.0
    d1, m1 = _diagonal(np.asarray(d, dtype=np.float32))
    s1 = _robust(d1)
    return 2.0 * _robust(_diagonal(m1)[0]) / s1 if s1 > 0.0 else 1.0


def texture_share(ratio: float) -> float:
    """``t`` in [0, 1] from :func:`texture_ratio` (see the module)."""
    lo, hi = TEXTURE_RATIO
    return float(np.clip((ratio - lo) / (hi - lo), 0.0, 1.0))


def noise_part(ratio: float) -> float:
    """The share of the finest detail's energy that is noise, from :func:`texture_ratio`: with
    noise of ratio :data:`WHITE_RATIO` and texture of ratio :data:`TEXTURE_SLOPE` in the
    finest detail, ``1 - (ratio^2 - WHITE^2) / (SLOPE^2 - WHITE^2)``, in [0, 1]."""
    w2, k2 = WHITE_RATIO**2, TEXTURE_SLOPE**2
    return float(np.clip(1.0 - (ratio * ratio - w2) / (k2 - w2), 0.0, 1.0))


def guarded_level(method: str, level: float, ratio: float) -> float:
    """``method``'s level lowered for the :func:`texture_ratio` of W, and at most
    :data:`LEVEL_CAP`."""
    level *= 1.0 - texture_share(ratio) * (1.0 - LEVEL_WITH_TEXTURE[method])
    return min(level, LEVEL_CAP.get(method, level))


def noise_variance(x: np.ndarray) -> float:
    """Mean variance of pixel-independent noise in ``x`` (finite ``H x W x C``): the mean square
    of its diagonal Haar detail (heavy tails included); 0 for an image smaller than 2x2."""
    if x.shape[0] < 2 or x.shape[1] < 2:
        return 0.0
    d = _diagonal(np.asarray(x, dtype=np.float32))[0]
    return _mean_square(d)


def gaussian(x: np.ndarray, sigma_px: float) -> np.ndarray:
    import cv2

    return as3d(
        cv2.GaussianBlur(np.ascontiguousarray(x, dtype=np.float32), (0, 0), sigma_px, borderType=cv2.BORDER_REFLECT)
    )


@lru_cache(maxsize=len(SURE_PX))
def centre_weight(sigma_px: float) -> float:
    """The centre weight of the 2D Gaussian :func:`gaussian` applies (its kernel's trace share)."""
    size = 2 * int(np.ceil(4 * sigma_px)) + 9
    impulse = np.zeros((size, size, 1), dtype=np.float32)
    impulse[size // 2, size // 2] = 1.0
    return float(gaussian(impulse, sigma_px)[size // 2, size // 2, 0])


def sure_gaussian(x: np.ndarray, variance: float) -> tuple[float, np.ndarray]:
    """``(sigma_px, G x)``: the Gaussian of :data:`SURE_PX` with the least SURE on ``x`` for
    pixel-independent noise of mean ``variance``, and its result."""
    best: tuple[float, float, np.ndarray] | None = None
    for s in SURE_PX:
        g = gaussian(x, s)
        risk = _mean_square(g - x) + variance * (2.0 * centre_weight(s) - 1.0)
        if best is None or risk < best[0]:
            best = (risk, s, g)
    assert best is not None
    return best[1], best[2]


def method_share(method: str, ratio: float, sigma: float) -> float:
    """``a``: the share of the method's result in the mix, for the :func:`texture_ratio` and
    the robust noise deviation ``sigma`` (display-encoded) of W."""
    noisy, quiet = SHARE_WITH_TEXTURE[method]
    lo, hi = NOISY_SIGMA
    textured = quiet + (noisy - quiet) * float(np.clip((sigma - lo) / (hi - lo), 0.0, 1.0))
    return SHARE[method] + texture_share(ratio) * (textured - SHARE[method])


def safeguard(method: str, x: np.ndarray, y: np.ndarray, ratio: float, sigma: float) -> np.ndarray:
    """The mix ``a y + (1 - a) G x`` of the method's result ``y`` (linear light) with the SURE
    Gaussian ``G`` of W ``x`` (linear light), for the :func:`texture_ratio` and the robust
    noise deviation ``sigma`` of display-encoded W (:func:`method_share`)."""
    a = method_share(method, ratio, sigma)
    variance = noise_variance(x) * noise_part(ratio)
    g = sure_gaussian(x, variance)[1]
    return (np.float32(a) * y + np.float32(1.0 - a) * g).astype(np.float32, copy=False)
