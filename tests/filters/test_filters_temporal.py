"""Temporal laws: identities, ends renormalised, flicker reduction, motion compensation."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.filters import Chain, FilterError, FrameContext, Temporal
from bary_comp.filters.temporal import warp_to
from tests.filters.helpers import smooth


def run_sequence(f, seq, blend_space="linear"):
    """What the pipeline does: each frame with the neighbours that exist."""
    r = f.radius_frames
    out = []
    for t in range(len(seq)):
        nb = {o: seq[t + o] for o in range(-r, r + 1) if 0 <= t + o < len(seq)}
        out.append(f(seq[t], FrameContext(frame=t, blend_space=blend_space, neighbours=nb)))
    return out


@pytest.mark.parametrize("kind", ["gaussian", "box", "median"])
@pytest.mark.parametrize("motion", ["none", "flow"])
def test_constant_sequence_is_unchanged(kind, motion, rng):
    w = smooth(rng)
    seq = [w] * 6
    for out in run_sequence(Temporal(2, kind, motion), seq):
        np.testing.assert_allclose(out, w, atol=1e-6)


def test_without_neighbours_is_identity(rng):
    w = smooth(rng)
    np.testing.assert_array_equal(Temporal(3)(w), w)
    np.testing.assert_array_equal(Temporal(3, motion="flow")(w, FrameContext(neighbours={0: w})), w)


def test_radius_frames_and_chain_radius():
    assert Temporal(3).radius_frames == 3
    assert Temporal(0).radius_frames == 0
    assert Chain([Temporal(2), Temporal(1, kind="box")]).radius_frames == 3


def test_weights_renormalised_at_the_ends():
    frames = [np.full((4, 4, 1), float(v), np.float32) for v in (0.0, 1.0, 2.0, 3.0)]
    f = Temporal(1, "box")
    out = run_sequence(f, frames)
    assert out[0][0, 0, 0] == pytest.approx(0.5)  # (0 + 1) / 2: offset -1 absent
    assert out[1][0, 0, 0] == pytest.approx(1.0)
    assert out[3][0, 0, 0] == pytest.approx(2.5)
    g = Temporal(2, "gaussian", sigma_frames=1.0)
    wts = np.exp(-(np.array([0, 1, 2]) ** 2) / 2.0)
    assert run_sequence(g, frames)[0][0, 0, 0] == pytest.approx(float((wts * [0, 1, 2]).sum() / wts.sum()), rel=1e-6)


def flicker(seq):
    return float(np.mean([np.abs(b - a).mean() for a, b in zip(seq, seq[1:])]))


@pytest.mark.parametrize("f", [Temporal(4, "box"), Temporal(6, "gaussian"), Temporal(4, "median")], ids=str)
def test_flicker_reduced_at_least_fivefold(f, rng):
    base = smooth(rng)
    n = 40
    gains = 1 + 0.3 * rng.standard_normal(n)
    seq = [(base * np.float32(g) + 0.02 * rng.standard_normal(base.shape)).astype(np.float32) for g in gains]
    out = run_sequence(f, seq)
    r = f.radius_frames
    assert flicker(out[r:-r]) * 5 <= flicker(seq[r:-r])


def translating(rng, n=7, step=2):
    tex = smooth(rng, h=96, w=96, sigma=2.0)
    return [np.roll(tex, step * t, axis=1) for t in range(n)]


def test_flow_leaves_less_ghosting_than_none(rng):
    seq = translating(rng)
    t = 3
    inner = (slice(12, -12), slice(16, -16))
    errs = {}
    for motion in ("none", "flow"):
        out = run_sequence(Temporal(2, "box", motion), seq)[t]
        errs[motion] = float(np.abs(out - seq[t])[inner].mean())
    assert errs["flow"] < 0.35 * errs["none"], errs


def test_warp_aligns_a_shifted_frame(rng):
    seq = translating(rng, n=2, step=3)
    warped = warp_to(seq[0], seq[1], FrameContext())
    inner = (slice(12, -12), slice(16, -16))
    assert np.abs(warped - seq[0])[inner].mean() < 0.3 * np.abs(seq[1] - seq[0])[inner].mean()


def test_median_rejects_an_outlier_frame(rng):
    w = smooth(rng)
    seq = [w, w, np.ones_like(w), w, w]
    out = run_sequence(Temporal(2, "median"), seq)[2]
    np.testing.assert_allclose(out, w, atol=1e-6)


def test_nonfinite_neighbours_left_out(rng):
    w = smooth(rng)
    bad = w.copy()
    bad[0:5, 0:5] = np.nan
    ctx = FrameContext(neighbours={-1: bad, 1: w})
    for kind in ("box", "gaussian", "median"):
        out = Temporal(1, kind)(w, ctx)
        np.testing.assert_allclose(out, w, atol=1e-6)


def test_bad_neighbour_is_filter_error(rng):
    w = smooth(rng)
    with pytest.raises(FilterError, match="temporal: neighbour -1"):
        Temporal(1)(w, FrameContext(neighbours={-1: w[:10]}))
