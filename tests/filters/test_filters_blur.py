"""Blur laws: mean kept, variance lowered, edge-aware kinds, guides."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.filters import Blur, FilterError, FrameContext, colour
from bary_comp.filters.blur import box_width
from tests.filters.helpers import smooth

KINDS = ("gaussian", "box", "median", "bilateral", "guided")


def noisy(rng, c=3, amp=0.02):
    """A gentle base (returned too) plus white noise."""
    x = np.arange(64, dtype=np.float32) / 64
    base = np.broadcast_to((0.5 + 0.1 * np.sin(2 * np.pi * x))[None, :, None], (48, 64, c))
    return (base + amp * rng.standard_normal((48, 64, c))).astype(np.float32), base


@pytest.mark.parametrize("kind", ["gaussian", "box"])
@pytest.mark.parametrize("sigma", [0.7, 2.0, 5.0, 11.0, 40.0])
def test_linear_kinds_keep_mean_lower_variance(kind, sigma, rng):
    w = rng.random((48, 64, 3), dtype=np.float32)
    out = Blur(sigma, kind)(w)
    np.testing.assert_allclose(out.mean(axis=(0, 1)), w.mean(axis=(0, 1)), atol=5e-6)
    assert (out.var(axis=(0, 1)) < 0.5 * w.var(axis=(0, 1))).all()


def test_mean_kept_in_linear_light_for_display_blend(rng):
    w = rng.random((48, 64, 3), dtype=np.float32)
    ctx = FrameContext(blend_space="display")
    out = Blur(3.0)(w, ctx)
    np.testing.assert_allclose(
        colour.srgb_decode(out).mean(axis=(0, 1)), colour.srgb_decode(w).mean(axis=(0, 1)), atol=1e-5
    )


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_lowers_variance_of_noise(kind, rng):
    w, base = noisy(rng)
    out = Blur(3.0, kind, eps=1e-2, sigma_value=0.2)(w, FrameContext(blend_space="display"))
    inner = (slice(8, -8), slice(8, -8))
    assert (out - base)[inner].var() < 0.25 * (w - base)[inner].var()
    assert abs(float(out.mean() - w.mean())) < 0.005


def test_gaussian_dct_path_matches_direct_path(rng):
    w = rng.random((48, 64, 3), dtype=np.float32)
    a = Blur(10.0)(w)  # cv2.GaussianBlur
    b = Blur(10.000001)(w)  # DCT domain
    np.testing.assert_allclose(a, b, atol=2e-5)


def test_box_width_matches_variance():
    assert box_width(0.0) == 1 and box_width(0.3) == 1
    for s in (1.0, 2.5, 7.0, 30.0):
        k = box_width(s)
        assert k % 2 == 1
        assert abs((k * k - 1) / 12 - s * s) <= k  # nearest odd width


def test_median_removes_salt_and_pepper(rng):
    w = np.full((32, 32, 1), 0.5, np.float32)
    w[rng.random((32, 32)) < 0.05] = 1.0
    for s in (1.0, 3.0):
        out = Blur(s, "median")(w)
        assert np.abs(out - 0.5).max() < 1 / 255 + 1e-6


@pytest.mark.parametrize("kind", ["bilateral", "guided"])
def test_edge_aware_kinds_keep_a_step(kind):
    w = np.zeros((32, 32, 3), np.float32)
    w[:, 16:] = 0.9
    out = Blur(4.0, kind)(w, FrameContext(blend_space="display"))
    np.testing.assert_allclose(out[:, :14], 0.0, atol=2e-3)
    np.testing.assert_allclose(out[:, 18:], 0.9, atol=2e-3)
    gauss = Blur(4.0)(w, FrameContext(blend_space="display"))
    assert np.abs(gauss[:, 13] - 0.0).max() > 0.05  # the plain blur does smear it


def test_guided_by_t0_follows_the_guide_edges(rng):
    guide = np.zeros((32, 64, 3), np.float32)
    guide[:, 32:] = 1.0
    w = (0.5 + 0.1 * rng.standard_normal((32, 64, 1))).astype(np.float32)
    w[:, 32:] += 0.3
    ctx = FrameContext(blend_space="display", guides={"t0": guide})
    out = Blur(5.0, "guided", guide="t0", eps=1e-3)(w, ctx)
    left, right = out[:, 4:26], out[:, 38:60]
    assert left.std() < 0.3 * w[:, 4:26].std() and right.std() < 0.3 * w[:, 38:60].std()
    assert float(right.mean() - left.mean()) > 0.25  # the step survives
    assert float(out[:, 33:36].mean() - out[:, 28:31].mean()) > 0.2  # ... and stays sharp
    plain = Blur(5.0, "box")(w, ctx)
    assert float(plain[:, 33:36].mean() - plain[:, 28:31].mean()) < 0.2


def test_guided_w_guide(rng):
    w = (0.5 + 0.1 * rng.standard_normal((32, 32, 3))).astype(np.float32)
    ctx = FrameContext(blend_space="display")
    a = Blur(3.0, "guided")(w, ctx)  # no "w" guide: W guides itself
    b = Blur(3.0, "guided")(w, FrameContext(blend_space="display", guides={"w": w}))
    np.testing.assert_allclose(a, b, atol=1e-6)
    flat = np.full_like(w, 0.5)
    c = Blur(3.0, "guided")(w, FrameContext(blend_space="display", guides={"w": flat}))
    assert c.std() < 0.5 * a.std()  # a flat guide smooths everything


def test_guided_missing_or_bad_guide_is_filter_error(rng):
    w = smooth(rng)
    with pytest.raises(FilterError, match="guide=t1"):
        Blur(3.0, "guided", guide="t1")(w)
    with pytest.raises(FilterError, match="guide"):
        Blur(3.0, "guided", guide="t0")(w, FrameContext(guides={"t0": np.zeros((5, 5, 3), np.float32)}))


def test_nonfinite_does_not_spread(rng):
    w = smooth(rng)
    bad = w.copy()
    bad[10:12, 10:12] = np.nan
    out = Blur(3.0)(bad)
    assert np.isnan(out[10:12, 10:12]).all()
    assert np.isfinite(np.delete(out.reshape(-1, 3), np.flatnonzero(np.isnan(bad).any(2)), axis=0)).all()
    # far from the hole, the same as without it
    np.testing.assert_allclose(out[30:, 40:], Blur(3.0)(w)[30:, 40:], atol=1e-5)
