"""The automatic level of the classical denoisers: the noise of W, estimated on the frame."""

from __future__ import annotations

import numpy as np

#: MAD of Gaussian noise over its standard deviation (Donoho's robust estimator).
MAD_TO_SIGMA = 0.6744897501960817
#: Per method: the method's smoothing setting at strength 1, as a multiple of the noise sigma
#: (NL-means ``h``, TV ``weight``, wavelet ``sigma``, the guided/bilateral edge threshold).
GAIN = {"guided": 4.0, "bilateral": 9.0, "nlmeans": 4.0, "tv": 2.0, "wavelet": 2.0}


def noise_sigma(d: np.ndarray) -> float:
    """Standard deviation of the white noise in ``d`` (finite ``H x W x C``), estimated robustly.

    Donoho's estimator on the finest diagonal Haar detail: for white noise of deviation s,
    ``(a - b - c + e) / 2`` over each 2x2 block has deviation s too, and its median absolute
    value over 0.6745 ignores the few blocks that straddle an edge. Averaged over the channels.
    An image smaller than 2x2 has no noise to measure (0).
    """
    h, w = (d.shape[0] // 2) * 2, (d.shape[1] // 2) * 2
    if h == 0 or w == 0:
        return 0.0
    x = d[:h, :w].astype(np.float64)
    hh = (x[0::2, 0::2] - x[0::2, 1::2] - x[1::2, 0::2] + x[1::2, 1::2]) / 2.0
    mad = np.median(np.abs(hh).reshape(-1, d.shape[2]), axis=0)
    return float(np.mean(mad) / MAD_TO_SIGMA)
