"""Grain: identity, determinism per (seed, frame), mean kept, zero stays zero."""

from __future__ import annotations

import numpy as np

from bary_comp.filters import FrameContext, Grain
from bary_comp.filters.grain import grain_texture
from tests.filters.helpers import smooth


def test_determinism_and_frames_differ(rng):
    w = smooth(rng)
    f = Grain(strength=0.4, seed=5)
    a = [f(w, FrameContext(frame=n)) for n in (1, 2, 1)]
    np.random.seed(0)
    np.testing.assert_array_equal(a[0], a[2])
    np.testing.assert_array_equal(a[0], f(w, FrameContext(frame=1)))
    assert not np.array_equal(a[0], a[1])
    assert not np.array_equal(a[0], Grain(strength=0.4, seed=6)(w, FrameContext(frame=1)))


def test_texture_is_normalised():
    g = grain_texture(64, 64, 2.0, 0, 0)
    assert abs(float(g.mean())) < 1e-5 and abs(float(g.std()) - 1.0) < 1e-4


def test_mean_kept_and_zero_stays_zero(rng):
    w = np.full((64, 64, 3), 0.5, np.float32)
    w[:, :8] = 0.0
    out = Grain(strength=0.5)(w, FrameContext(blend_space="display"))
    assert abs(float(out[:, 8:].mean()) - 0.5) < 0.01
    assert (out[:, :8] == 0).all()
    assert out[:, 8:].std() > 0.1


def test_scale_sets_feature_size():
    fine = grain_texture(64, 64, 0.5, 0, 0)
    coarse = grain_texture(64, 64, 4.0, 0, 0)
    # neighbouring pixels correlate more with a coarser grain
    corr = lambda g: float(np.corrcoef(g[:, :-1].ravel(), g[:, 1:].ravel())[0, 1])  # noqa: E731
    assert corr(coarse) > corr(fine) + 0.2
