"""Colour helpers: sRGB transfer, Oklab against Ottosson's published values, HSV vs colorsys."""

from __future__ import annotations

import colorsys

import numpy as np
import pytest

from bary_comp.filters import REC709_TO_XYZ, colour


def test_srgb_round_trip_and_known_points():
    x = np.linspace(-0.5, 2.0, 1001, dtype=np.float32)
    np.testing.assert_allclose(colour.srgb_decode(colour.srgb_encode(x)), x, atol=2e-6)
    assert colour.srgb_encode(np.float32(0.0)) == 0.0
    assert abs(float(colour.srgb_encode(np.float32(1.0))) - 1.0) < 1e-6
    assert abs(float(colour.srgb_encode(np.float32(0.18))) - 0.4613561) < 1e-5
    assert abs(float(colour.srgb_decode(np.float32(0.5))) - 0.2140411) < 1e-6
    # odd-symmetric, monotone
    np.testing.assert_allclose(colour.srgb_encode(-x), -colour.srgb_encode(x))
    assert np.all(np.diff(colour.srgb_encode(x)) > 0)


def test_nonfinite_transfer_no_warning():
    x = np.array([np.nan, np.inf, -np.inf], dtype=np.float32)
    e = colour.srgb_encode(x)
    assert np.isnan(e[0]) and e[1] == np.inf and e[2] == -np.inf


# Björn Ottosson's test table: XYZ -> Oklab.
OKLAB_TABLE = [
    ((0.950, 1.000, 1.089), (1.000, 0.000, 0.000)),
    ((1.000, 0.000, 0.000), (0.450, 1.236, -0.019)),
    ((0.000, 1.000, 0.000), (0.922, -0.671, 0.263)),
    ((0.000, 0.000, 1.000), (0.153, -1.415, -0.449)),
]


@pytest.mark.parametrize("xyz,lab", OKLAB_TABLE)
def test_oklab_published_values(xyz, lab):
    rgb = np.linalg.solve(REC709_TO_XYZ, np.array(xyz))
    got = colour.linear_to_oklab(rgb[None], REC709_TO_XYZ)[0]
    np.testing.assert_allclose(got, lab, atol=2.5e-3)


def test_oklab_round_trip_and_white_is_achromatic():
    rng = np.random.default_rng(0)
    rgb = rng.random((500, 3)) * 1.2 - 0.1
    lab = colour.linear_to_oklab(rgb, REC709_TO_XYZ)
    np.testing.assert_allclose(colour.oklab_to_linear(lab, REC709_TO_XYZ), rgb, atol=1e-9)
    grey = colour.linear_to_oklab(np.array([[0.2, 0.2, 0.2], [1.0, 1.0, 1.0]]), REC709_TO_XYZ)
    np.testing.assert_allclose(grey[:, 1:], 0.0, atol=1e-7)
    assert abs(grey[1, 0] - 1.0) < 1e-7


def test_hsv_shift_matches_colorsys():
    rng = np.random.default_rng(1)
    rgb = rng.random((200, 3)).astype(np.float32)
    for shift in (25.0, -140.0, 300.0):
        got = colour.hsv_hue_shift(rgb, shift)
        for p, g in zip(rgb, got):
            h, s, v = colorsys.rgb_to_hsv(*map(float, p))
            ref = colorsys.hsv_to_rgb((h + shift / 360.0) % 1.0, s, v)
            np.testing.assert_allclose(g, ref, atol=2e-6)


def test_hsv_saturation_matches_colorsys():
    rng = np.random.default_rng(2)
    rgb = rng.random((200, 3)).astype(np.float32)
    got = colour.hsv_saturation(rgb, 0.4)
    for p, g in zip(rgb, got):
        h, s, v = colorsys.rgb_to_hsv(*map(float, p))
        np.testing.assert_allclose(g, colorsys.hsv_to_rgb(h, s * 0.4, v), atol=2e-6)
