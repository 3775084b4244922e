"""The filters' colour maths against colour-science, the reference implementation."""

import warnings

import numpy as np

from bary_comp.filters.base import REC709_TO_XYZ
from bary_comp.filters.colour import linear_to_oklab, oklab_to_linear


def _colour():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message='"Matplotlib" related API')
        import colour
    return colour


def test_oklab_matches_colour_science():
    colour = _colour()
    rgb = np.random.default_rng(0).random((32, 3)).astype(np.float32)
    xyz = rgb.astype(np.float64) @ REC709_TO_XYZ.T
    ref = colour.XYZ_to_Oklab(xyz)
    np.testing.assert_allclose(linear_to_oklab(rgb, REC709_TO_XYZ), ref, atol=2e-3)
    np.testing.assert_allclose(oklab_to_linear(linear_to_oklab(rgb, REC709_TO_XYZ), REC709_TO_XYZ), rgb, atol=1e-4)


def test_rec709_matrices_match_colour_science():
    from bary_comp.colour.primaries import rgb_to_xyz

    colour = _colour()
    bt709 = colour.RGB_COLOURSPACES["ITU-R BT.709"]
    np.testing.assert_allclose(REC709_TO_XYZ, bt709.matrix_RGB_to_XYZ, atol=1e-6)
    chroma = (*bt709.primaries.reshape(-1), *bt709.whitepoint)
    np.testing.assert_allclose(rgb_to_xyz(chroma), bt709.matrix_RGB_to_XYZ, atol=1e-6)
