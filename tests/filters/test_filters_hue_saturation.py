"""Hue and saturation laws."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.filters import REC709_TO_XYZ, FrameContext, Hue, Saturation, colour
from tests.filters.helpers import smooth

# Display P3 (D65) primaries, to check that ctx.rgb_to_xyz is honoured.
P3_TO_XYZ = np.array(
    [[0.4865709, 0.2656677, 0.1982173], [0.2289746, 0.6917385, 0.0792869], [0.0, 0.0451134, 1.0439444]]
)


@pytest.mark.parametrize("space", ["oklch", "hsv"])
def test_full_turn_is_identity(space, ctx, rng):
    w = smooth(rng)
    for turn in (360.0, -360.0, 720.0):
        np.testing.assert_array_equal(Hue(turn, space)(w, ctx), w)
    # close to a full turn is close to identity, not a special case only
    np.testing.assert_allclose(Hue(359.999, space)(w, ctx), w, atol=1e-4)


@pytest.mark.parametrize("space", ["oklch", "hsv"])
@pytest.mark.parametrize("a,b", [(30.0, 45.0), (-100.0, 250.0), (170.0, 200.0)])
def test_two_shifts_add(space, a, b, ctx, rng):
    w = smooth(rng)
    twice = Hue(b, space)(Hue(a, space)(w, ctx), ctx)
    np.testing.assert_allclose(twice, Hue(a + b, space)(w, ctx), atol=2e-5)


@pytest.mark.parametrize("space", ["oklch", "hsv"])
@pytest.mark.parametrize("matrix", [REC709_TO_XYZ, P3_TO_XYZ], ids=["rec709", "p3"])
def test_grey_unchanged(space, matrix, rng):
    g = smooth(rng, c=1)
    grey = np.repeat(g, 3, axis=2)
    for bs in ("linear", "display"):
        c = FrameContext(blend_space=bs, rgb_to_xyz=matrix)
        for shift in (30.0, 123.0, -90.0):
            np.testing.assert_allclose(Hue(shift, space)(grey, c), grey, atol=1e-6)


def test_oklch_keeps_lightness_and_chroma(rng):
    w = smooth(rng)
    out = Hue(77.0)(w)
    lab0 = colour.linear_to_oklab(w, REC709_TO_XYZ)
    lab1 = colour.linear_to_oklab(out, REC709_TO_XYZ)
    np.testing.assert_allclose(lab1[..., 0], lab0[..., 0], atol=1e-5)
    np.testing.assert_allclose(np.hypot(lab1[..., 1], lab1[..., 2]), np.hypot(lab0[..., 1], lab0[..., 2]), atol=1e-5)
    dh = np.angle(
        np.exp(1j * (np.arctan2(lab1[..., 2], lab1[..., 1]) - np.arctan2(lab0[..., 2], lab0[..., 1]))), deg=True
    )
    chroma = np.hypot(lab0[..., 1], lab0[..., 2]) > 1e-3
    np.testing.assert_allclose(dh[chroma], 77.0, atol=0.05)


def test_hue_respects_the_primaries(rng):
    w = smooth(rng)
    a = Hue(60.0)(w, FrameContext(rgb_to_xyz=REC709_TO_XYZ))
    b = Hue(60.0)(w, FrameContext(rgb_to_xyz=P3_TO_XYZ))
    assert np.abs(a - b).max() > 1e-3


def test_hue_shift_toward_green():
    red = np.zeros((4, 4, 3), np.float32)
    red[..., 0] = 0.8
    red[..., 1] = 0.1
    out = Hue(90.0)(red)
    assert (out[..., 1] > out[..., 0]).all()  # green now dominates


@pytest.mark.parametrize("space", ["oklch", "hsv"])
def test_saturation_zero_leaves_no_chroma(space, ctx, rng):
    w = smooth(rng)
    out = Saturation(0.0, space)(w, ctx)
    np.testing.assert_allclose(out - out[..., :1], 0.0, atol=2e-6)
    if space == "oklch":
        lab = colour.linear_to_oklab(colour.to_linear(out, ctx), ctx.rgb_to_xyz)
        np.testing.assert_allclose(lab[..., 1:], 0.0, atol=1e-6)
        lab_in = colour.linear_to_oklab(colour.to_linear(w, ctx), ctx.rgb_to_xyz)
        np.testing.assert_allclose(lab[..., 0], lab_in[..., 0], atol=1e-5)
    else:
        np.testing.assert_allclose(
            out[..., 0], colour.from_display(colour.to_display(w, ctx).max(axis=2), ctx), atol=2e-6
        )


@pytest.mark.parametrize("space", ["oklch", "hsv"])
def test_saturation_scales_chroma(space, rng):
    w = smooth(rng)
    up = Saturation(2.0, space)(w)
    assert up.std(axis=2).mean() > 1.5 * w.std(axis=2).mean()
    half = Saturation(0.5, space)(w)
    assert half.std(axis=2).mean() < 0.7 * w.std(axis=2).mean()


def test_saturation_out_of_gamut_passes_through(rng):
    w = smooth(rng)
    out = Saturation(6.0)(w)
    assert out.min() < 0.0 or out.max() > 1.0  # not clipped by the filter
    assert np.isfinite(out).all()
