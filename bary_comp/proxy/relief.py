"""Heights of a region's relief, in pixels, on its pixel grid.

Inflation (as Ink-and-Ray's): solve the Poisson equation ``-laplacian(f) = 1`` inside the region
with ``f = 0`` outside it, then ``h = relief_px * (f / max f) ** (1 - round / 2)``. Poisson's
solution is smooth everywhere inside (the distance to the outline, the other usual choice, has a
crease along the region's medial axis that shading shows), it rises linearly from the outline,
and over a disc it is the paraboloid ``(R^2 - r^2) / 4``; the exponent 1/2 of ``round = 1`` turns
that into ``sqrt(R^2 - r^2)``, a sphere's cap with a vertical tangent at the outline, and
``round = 0`` keeps the paraboloid (a flatter, pillow-like edge).

The 5-point stencil puts the boundary at the outside pixel centres, half a pixel beyond the
outline, so a disc's solution is the paraboloid of a disc half a pixel wider (to 2 %); the mesh's
outline vertices get height 0 all the same.

Large regions are solved on a coarser grid (at most ``MAX_UNKNOWNS`` unknowns, scipy's sparse
direct solver), interpolated back and smoothed at full resolution by Jacobi steps, which settle
the pixels next to the outline that the coarse grid cannot place.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sparse
from scipy import ndimage
from scipy.sparse.linalg import spsolve

MAX_UNKNOWNS = 12_000


def _poisson(inside: np.ndarray) -> np.ndarray:
    """``-laplacian(f) = 1`` on the True pixels of ``inside``, ``f = 0`` elsewhere (5-point stencil, unit spacing)."""
    index = np.full(inside.shape, -1, np.int64)
    n = int(inside.sum())
    index[inside] = np.arange(n)
    ys, xs = np.nonzero(inside)
    rows, cols = [np.arange(n)], [np.arange(n)]
    values = [np.full(n, 4.0)]
    h, w = inside.shape
    for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        y2, x2 = ys + dy, xs + dx
        ok = (y2 >= 0) & (y2 < h) & (x2 >= 0) & (x2 < w)
        j = np.full(n, -1, np.int64)
        j[ok] = index[y2[ok], x2[ok]]
        keep = j >= 0
        rows.append(np.flatnonzero(keep))
        cols.append(j[keep])
        values.append(np.full(int(keep.sum()), -1.0))
    matrix = sparse.csc_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    out = np.zeros(inside.shape, np.float64)
    out[inside] = spsolve(matrix, np.ones(n))
    return out


def _jacobi(f: np.ndarray, inside: np.ndarray, steps: int) -> np.ndarray:
    for _ in range(steps):
        padded = np.pad(f, 1)
        f = np.where(
            inside, 0.25 * (padded[:-2, 1:-1] + padded[2:, 1:-1] + padded[1:-1, :-2] + padded[1:-1, 2:] + 1.0), 0.0
        )
    return f


def poisson_height(inside: np.ndarray) -> np.ndarray:
    """Poisson's solution over a region (float64, 0 outside), coarse-to-fine for large ones."""
    n = int(inside.sum())
    factor = max(1, math.ceil(math.sqrt(n / MAX_UNKNOWNS)))
    if factor == 1:
        return _poisson(inside)
    h, w = inside.shape
    rows, cols = -(-h // factor), -(-w // factor)
    padded = np.zeros((rows * factor, cols * factor), np.float64)
    padded[:h, :w] = inside
    coarse_inside = padded.reshape(rows, factor, cols, factor).mean(axis=(1, 3)) > 0.5
    # A grid of spacing k solves for f / k^2.
    coarse = _poisson(coarse_inside) * factor**2
    y = (np.arange(h) + 0.5) / factor - 0.5
    x = (np.arange(w) + 0.5) / factor - 0.5
    fine = ndimage.map_coordinates(coarse, np.meshgrid(y, x, indexing="ij"), order=1, mode="nearest")
    fine = np.where(inside, fine, 0.0)
    return _jacobi(fine, inside, 2 * factor * factor)


def inflate(inside: np.ndarray, relief_px: float, round_: float) -> np.ndarray:
    """Heights in pixels (float32, 0 outside, ``relief_px`` at the highest point)."""
    f = poisson_height(inside)
    top = float(f.max())
    if top <= 0:
        return np.zeros(inside.shape, np.float32)
    return (relief_px * (np.clip(f, 0.0, None) / top) ** (1.0 - 0.5 * round_)).astype(np.float32)


def half_width_px(inside: np.ndarray) -> float:
    """The largest distance from the region's pixel centres to its outline: the default relief,
    which makes a round cross-section with ``round = 1``."""
    distance = ndimage.distance_transform_edt(np.pad(inside, 1))
    return max(float(distance.max()) - 0.5, 0.5)
