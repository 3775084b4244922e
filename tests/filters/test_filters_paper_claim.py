"""The paper's blur claim as a measured property.

Blurring W in a barycentric composite C = T0 + W (T1 - T0) keeps the textures of both
paintings: the transition gets soft but the brush strokes stay sharp. The classical
premultiplied layer T1 * W (and blurring the composite itself) loses that edge energy.
"""

from __future__ import annotations

import numpy as np

from bary_comp.filters import Blur
from bary_comp.pipeline.blend import composite
from tests.filters.helpers import box_mean


def edge_energy(img: np.ndarray) -> float:
    gy, gx = np.gradient(img.astype(np.float64), axis=(0, 1))
    return float(np.hypot(gx, gy).sum())


def painting(rng, h, w):
    """A textured 'painting': random brush-stroke-like texture in [0.1, 0.9]."""
    strokes = rng.random((h, w, 3))
    strokes = 0.6 * strokes + 0.4 * box_mean(rng.random((h, w, 3)).astype(np.float32), 3)
    return (0.1 + 0.8 * strokes).astype(np.float32)


def test_blurred_w_keeps_edge_energy(rng):
    h, w = 64, 96
    t0, t1 = painting(rng, h, w), painting(rng, h, w)
    yy, xx = np.mgrid[0:h, 0:w]
    wmap = (((yy - 32) ** 2 + (xx - 60) ** 2) < 20**2).astype(np.float32)[:, :, None]  # a disc of T1
    soft = Blur(6.0)(wmap)
    bary = composite(t0, t1, soft)
    classical = t1 * soft
    sharp = composite(t0, t1, wmap)
    blurred_image = Blur(6.0)(sharp)
    e_bary, e_classic, e_blurimg = edge_energy(bary), edge_energy(classical), edge_energy(blurred_image)
    assert e_bary > 2.5 * e_classic, (e_bary, e_classic)
    assert e_bary > 5.0 * e_blurimg, (e_bary, e_blurimg)
    # and the barycentric composite keeps nearly all of the sharp composite's edge energy
    assert e_bary > 0.85 * edge_energy(sharp)
