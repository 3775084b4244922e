"""RGB-to-XYZ matrices from chromaticities (SMPTE RP 177 normalised primary matrix)."""

from __future__ import annotations

import numpy as np


def rgb_to_xyz(chromaticities: tuple[float, ...]) -> np.ndarray:
    """3x3 matrix from linear RGB to CIE XYZ for ``(xr, yr, xg, yg, xb, yb, xw, yw)``."""
    xr, yr, xg, yg, xb, yb, xw, yw = chromaticities
    prim = np.array([[x / y, 1.0, (1 - x - y) / y] for x, y in ((xr, yr), (xg, yg), (xb, yb))]).T
    white = np.array([xw / yw, 1.0, (1 - xw - yw) / yw])
    scale = np.linalg.solve(prim, white)
    return prim * scale
