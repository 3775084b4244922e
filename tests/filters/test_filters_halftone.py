"""Halftone: the screen against an independent numpy computation, coverage, angles per channel."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bary_comp import filters as F
from bary_comp.filters import FrameContext

DISPLAY = FrameContext(frame=0, blend_space="display")


def reference_threshold(h, w, period, angle_deg, shape, phase):
    """The documented screen, in float64: cell position, then the covered fraction of the cell."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    a = math.radians(angle_deg)
    u = (x * math.cos(a) + y * math.sin(a)) / period + phase[0]
    v = (-x * math.sin(a) + y * math.cos(a)) / period + phase[1]
    fu, fv = u % 1.0 - 0.5, v % 1.0 - 0.5
    if shape == "line":
        return 2 * np.abs(fv)
    if shape == "square":
        return 4 * np.maximum(np.abs(fu), np.abs(fv)) ** 2
    r = np.hypot(fu, fv)
    # Disc of radius r in the unit square: minus four circular segments beyond the sides.
    rr = np.maximum(r, 0.5)
    segment = rr**2 * np.arccos(0.5 / rr) - 0.5 * np.sqrt(rr**2 - 0.25)
    return np.pi * r**2 - 4 * np.where(r > 0.5, segment, 0.0)


@pytest.mark.parametrize("shape", ["round", "square", "line"])
@pytest.mark.parametrize("angle", [0.0, 15.0, 45.0, -30.0])
def test_screen_equals_numpy(shape, angle, rng):
    h, w = 40, 52
    v = np.clip(rng.random((h, w, 1)), 0, 1).astype(np.float32)
    out = F.halftone(v, shape=shape, dots_per_100px=12.5, angles_deg=(angle,), seed=3, ctx=DISPLAY)
    phase = np.random.default_rng([3, 0]).random(2)
    t = reference_threshold(h, w, 8.0, angle, shape, phase)
    want = ((t < v[:, :, 0]) | (v[:, :, 0] >= 1)).astype(np.float32)
    # float32 screen positions against float64: pixels on a threshold may flip.
    assert np.mean(out[:, :, 0] != want) < 0.002
    assert set(np.unique(out)) <= {0.0, 1.0}


@pytest.mark.parametrize("shape", ["round", "square", "line"])
@pytest.mark.parametrize("value", [0.05, 0.3, 0.5, 0.77, 0.95])
def test_a_flat_area_is_covered_by_its_value(shape, value):
    w = np.full((200, 200, 1), value, np.float32)
    out = F.halftone(w, shape=shape, dots_per_100px=10.0, angles_deg=(20.0,), ctx=DISPLAY)
    assert abs(float(out.mean()) - value) < 0.01


def test_ends_and_nan():
    w = np.zeros((30, 30, 3), np.float32)
    w[:10] = 1.0
    w[12, 12] = np.nan
    out = F.halftone(w)
    assert (out[:10] == 1).all() and (out[15:] == 0).all()
    assert np.isnan(out[12, 12]).all() and np.isfinite(out[13:]).all()


def test_channels_use_their_own_angles():
    w = np.full((60, 60, 3), 0.4, np.float32)
    out = F.halftone(w, angles_deg=(15.0, 75.0, 0.0), ctx=DISPLAY)
    assert not np.array_equal(out[:, :, 0], out[:, :, 1])
    alike = F.halftone(w, angles_deg=(15.0,), ctx=DISPLAY)
    assert np.array_equal(alike[:, :, 0], alike[:, :, 2])
    np.testing.assert_array_equal(alike[:, :, 0], out[:, :, 0])
    luma = F.halftone(w, mode="luma", angles_deg=(30.0,), ctx=DISPLAY)
    assert np.array_equal(luma[:, :, 0], luma[:, :, 1])


def test_frequency_is_dots_per_100_px():
    # Square dots at angle 0 and 10 dots / 100 px: 10 px cells, so W = 0.25 gives 5 px squares.
    w = np.full((100, 100, 1), 0.25, np.float32)
    out = F.halftone(w, shape="square", dots_per_100px=10.0, angles_deg=(0.0,), ctx=DISPLAY)[:, :, 0]
    rows = out.sum(axis=1)
    assert sorted(set(rows.tolist())) == [0.0, 50.0]  # rows through the dots hold 10 dots of 5 px
    assert int((rows > 0).sum()) == 50
