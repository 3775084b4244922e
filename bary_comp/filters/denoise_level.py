"""The automatic level of the classical denoisers, from the finest detail of the frame.

Two robust measures of the finest detail of display-encoded W, each the median absolute value
over 0.6745 (Donoho's estimator), so that the few large values of edges and fireflies do not
count; white noise of deviation s gives s for both:

- the diagonal Haar detail ``D = (a - b - c + e) / 2`` of each 2x2 block ``[[a, b], [c, e]]``:
  the noise ``sigma``. Ramps of shading (first order) give no D, and the picture puts little
  of its detail there.
- the second differences ``(x[i-1] - 2 x[i] + x[i+1]) / sqrt(6)`` along the rows and down the
  columns: ``sigma_2``. Texture (a bump-mapped wall, grass) puts its detail there first.

The noise share ``nu = min(1, sigma / sigma_2)^2`` is the part of the finest detail that is
noise: 0.9-1 on the smooth surfaces of a render, lower where W has texture of its own (0.57 on
a bump-mapped ground at 64 samples per pixel). Each method's level is
``gain * strength * sigma * nu^NU_POWER``: a W with texture of its own is smoothed less, so that
its texture is not taken for noise.

Fireflies: the medians ignore them, so ``sigma`` measures the body of a path tracer's noise,
not its tail; the methods' gains are set on renders that have both (the fireflies are then
what the body's level leaves, and the linear-light mean of the denoisers spreads their energy
instead of keeping or dropping it).

With the level estimated, :mod:`filters.denoise_guard` then mixes the method's result with
the plain Gaussian of least SURE (and lowers some levels on texture, caps the guided one).

The gains (:data:`GAIN`) and :data:`NU_POWER` were chosen on the ``tune`` part of
``benchmarks/denoise_set.py`` (Cycles scenes at 4, 16 and 64 samples per pixel and the
project's own Cycles frames); docs/benchmarks.md reports them on the other scenes.
"""

from __future__ import annotations

import numpy as np

#: MAD of Gaussian noise over its standard deviation (Donoho's robust estimator).
MAD_TO_SIGMA = 0.6744897501960817
#: Per method: the method's smoothing setting at strength 1, as a multiple of
#: ``sigma * nu^NU_POWER`` (the guided filter's and the bilateral's edge threshold, NL-means
#: ``h``, TV ``weight``, the wavelet threshold). Large because a path tracer's noise is
#: heavy-tailed (fireflies): its deviation is 1.3-2 times what the robust estimate of the
#: finest detail measures. (Nearly independent between pixels: Cycles samples its pixel
#: filter by importance; see :mod:`filters.denoise_guard`.)
GAIN = {"guided": 9.6, "bilateral": 12.0, "nlmeans": 2.8, "tv": 2.0, "wavelet": 0.72}
#: How fast the level falls with the noise share ``nu``.
NU_POWER = 4.0


def detail_sigmas(d: np.ndarray) -> tuple[float, float]:
    """``(sigma, sigma_2)``: robust deviations of the finest diagonal Haar detail and of the
    second differences of ``d`` (finite ``H x W x C``), averaged over the channels; zeros for an
    image smaller than 3x3."""
    if d.shape[0] < 3 or d.shape[1] < 3:
        return 0.0, 0.0
    c = d.shape[2]

    def robust(x: np.ndarray) -> float:
        return float(np.mean(np.median(np.abs(x).reshape(-1, c), axis=0)) / MAD_TO_SIGMA)

    h, w = (d.shape[0] // 2) * 2, (d.shape[1] // 2) * 2
    x = d.astype(np.float64)
    diag = (x[0:h:2, 0:w:2] - x[0:h:2, 1:w:2] - x[1:h:2, 0:w:2] + x[1:h:2, 1:w:2]) / 2.0
    k = 1.0 / np.sqrt(6.0)
    rows = (x[:, :-2] - 2.0 * x[:, 1:-1] + x[:, 2:]) * k
    cols = (x[:-2] - 2.0 * x[1:-1] + x[2:]) * k
    return robust(diag), 0.5 * (robust(rows) + robust(cols))


def noise_sigma(d: np.ndarray) -> float:
    """Standard deviation of the white noise in ``d`` (finite ``H x W x C``), estimated robustly
    from the finest diagonal Haar detail (see the module); 0 for an image smaller than 3x3."""
    return detail_sigmas(d)[0]


def noise_share(d: np.ndarray) -> float:
    """``nu``: the share of the finest detail of ``d`` that is noise, in [0, 1] (1 for a flat
    image, whose detail is all noise or none)."""
    sigma, sigma_2 = detail_sigmas(d)
    return 1.0 if sigma_2 <= sigma else (sigma / sigma_2) ** 2


def method_level(method: str, strength: float, d: np.ndarray) -> tuple[float, float, float]:
    """``(level, sigma, damping)`` of a classical method on the display-encoded frame ``d``:
    ``damping = nu^NU_POWER``, the factor by which texture of W's own lowers the level."""
    damping = noise_share(d) ** NU_POWER
    sigma = noise_sigma(d)
    return GAIN[method] * strength * sigma * damping, sigma, damping


#: The Gaussian (px) of the linear mean that the classical methods keep of W:
#: ``KEPT_PX[0] + KEPT_PX[1] * sigma``, clipped to ``[KEPT_PX[0], KEPT_PX[2]]``. Noisier frames
#: keep less of their own coarse detail (it is noise too); see ``filters.denoise``.
KEPT_PX = (0.5, 8.0, 1.5)


def kept_px(sigma: float) -> float:
    """The Gaussian (px) of W's linear mean that the classical methods keep, for the noise
    ``sigma`` (display-encoded units): 0.5 px for a clean frame, up to 1.5 px from sigma 0.125."""
    lo, slope, hi = KEPT_PX
    return float(min(hi, lo + slope * sigma))
