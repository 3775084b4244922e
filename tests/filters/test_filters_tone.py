"""Tone filters: levels, gamma, contrast, posterize, ramp, invert, clamp."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.filters import (
    Clamp,
    Contrast,
    FilterError,
    FrameContext,
    Gamma,
    Invert,
    Levels,
    Posterize,
    Ramp,
    colour,
)
from bary_comp.pipeline.blend import composite
from tests.filters.helpers import smooth

DISPLAY = FrameContext(blend_space="display")


def test_levels_maps_its_points():
    w = np.array([0.1, 0.8, 0.45], np.float32).reshape(1, 3, 1)
    out = Levels(in_black=0.1, in_white=0.8, out_black=0.2, out_white=0.6)(w, DISPLAY)
    np.testing.assert_allclose(out.ravel(), [0.2, 0.6, 0.4], atol=1e-6)
    mid = Levels(gamma=2.0)(np.full((1, 1, 1), 0.25, np.float32), DISPLAY)
    assert mid.item() == pytest.approx(0.5, abs=1e-6)  # gamma > 1 brightens


def test_levels_works_on_display_values_in_linear_blend():
    w = np.full((1, 1, 3), 0.5, np.float32)
    out = Levels(out_white=0.5)(colour.srgb_decode(w))
    np.testing.assert_allclose(colour.srgb_encode(out), 0.25, atol=1e-6)


def test_levels_cross_field_validation():
    with pytest.raises(FilterError, match=r"levels: option in_white=0\.3.*in_black=0\.5"):
        Levels(in_black=0.5, in_white=0.3)


def test_gamma_inverse_and_sign(rng, ctx):
    w = smooth(rng)
    np.testing.assert_allclose(Gamma(1 / 2.2)(Gamma(2.2)(w, ctx), ctx), w, atol=2e-6)
    neg = np.array([-0.25, 0.25], np.float32).reshape(1, 2, 1)
    out = Gamma(2.0)(neg, DISPLAY).ravel()
    np.testing.assert_allclose(out, [-0.5, 0.5], atol=1e-6)


def test_contrast_keeps_pivot_and_scales(rng):
    w = smooth(rng)
    out = Contrast(2.0, pivot=0.4)(w, DISPLAY)
    np.testing.assert_allclose(out - 0.4, 2.0 * (w - 0.4), atol=1e-6)
    flat = Contrast(0.0, pivot=0.3)(w, DISPLAY)
    np.testing.assert_allclose(flat, 0.3, atol=1e-7)


@pytest.mark.parametrize("bands", [2, 4, 7])
def test_posterize_hard_gives_only_its_bands(bands, rng, ctx):
    w = smooth(rng)
    d = colour.to_display(Posterize(bands)(w, ctx), ctx) * (bands - 1)
    np.testing.assert_allclose(d, np.rint(d), atol=1e-4)
    assert len(np.unique(np.rint(d))) <= bands


def test_posterize_soft_is_continuous_and_monotone():
    x = np.linspace(0, 1, 2001, dtype=np.float32).reshape(1, -1, 1)
    for s in (0.1, 0.5, 0.9):
        y = Posterize(4, softness=s)(x, DISPLAY).ravel()
        assert np.all(np.diff(y) >= -1e-7)
        assert np.abs(np.diff(y)).max() < 0.02
        assert y[0] == 0 and y[-1] == pytest.approx(1.0)


def test_ramp_maps_stops_to_values_and_holds_ends():
    f = Ramp(stops=(0.2, 0.5, 0.5, 0.9), values=(0.1, 0.4, 0.8, 1.0))
    x = np.array([0.0, 0.2, 0.35, 0.49999, 0.5, 0.7, 0.9, 1.0, 1.5], np.float32).reshape(1, -1, 1)
    y = f(x, DISPLAY).ravel()
    np.testing.assert_allclose(y[[0, 1, 2, 6, 7, 8]], [0.1, 0.1, 0.25, 1.0, 1.0, 1.0], atol=1e-6)
    assert y[3] == pytest.approx(0.4, abs=1e-4) and y[4] == pytest.approx(0.8, abs=1e-6)  # a hard step


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"stops": (0.0, 1.0), "values": (0.0, 0.5, 1.0)}, "values"),
        ({"stops": (0.5, 0.2), "values": (0.0, 1.0)}, "non-decreasing"),
        ({"stops": (0.0,), "values": (0.0,)}, "stops"),
        ({"stops": (0.0, 1.5), "values": (0.0, 1.0)}, "stops"),
        ({"stops": "0/1", "values": (0.0, 1.0)}, "stops"),
    ],
)
def test_ramp_validation(kwargs, match):
    with pytest.raises(FilterError, match=match):
        Ramp(**kwargs)


def test_invert_twice_is_identity_and_swaps_t0_t1(rng, ctx):
    w = smooth(rng)
    np.testing.assert_allclose(Invert()(Invert()(w, ctx), ctx), w, rtol=0, atol=1e-7)
    t0, t1 = smooth(rng), smooth(rng)
    a = composite(t0, t1, Invert()(w, ctx))
    b = composite(t1, t0, w)
    np.testing.assert_allclose(a, b, atol=1e-6)


def test_clamp_bounds_and_validation(rng):
    w = (smooth(rng) * 3 - 1).astype(np.float32)
    out = Clamp(0.2, 0.7)(w)
    assert out.min() >= 0.2 and out.max() <= 0.7
    with pytest.raises(FilterError, match="hi"):
        Clamp(0.8, 0.2)
