"""Values of the blend's weights and of in-place blends, against numpy (mutants that survived
the rest of the suite: docs/testing.md)."""

import numpy as np
import pytest

from bary_comp.pipeline.blend import blend_weights, composite


@pytest.mark.parametrize("channels", [2, 3])
@pytest.mark.parametrize("finite", [False, True])
def test_alpha_weight_is_the_mean_of_the_clamped_channels(channels, finite):
    rng = np.random.default_rng(3)
    w = rng.uniform(-0.5, 1.5, (4, 5, channels)).astype(np.float32)
    w[..., 0] *= 0.25  # channels that differ, so a mean of the wrong channels shows
    got = blend_weights(w, clamp=True, alpha_weight=True, finite=finite)
    clamped = np.clip(w.astype(np.float64), 0.0, 1.0)
    assert got.shape == (4, 5, channels + 1) and got.dtype == np.float32
    np.testing.assert_array_equal(got[..., :channels], clamped.astype(np.float32))
    np.testing.assert_allclose(got[..., channels], clamped.mean(axis=2), rtol=0, atol=1e-6)
    # float32 numpy's own mean, bit for bit: a sum and a division, rounded once each
    want = clamped.astype(np.float32).mean(axis=2, dtype=np.float32)
    np.testing.assert_array_equal(got[..., channels], want)


def test_a_grey_w_is_its_own_alpha_weight():
    w = np.array([[[0.2], [0.9]]], np.float32)
    got = blend_weights(w, clamp=True, alpha_weight=True)
    np.testing.assert_array_equal(got, w)


def test_unclamped_weights_still_replace_nan_and_inf():
    w = np.array([[[np.nan, np.inf, -np.inf], [1.5, -0.25, 0.5]]], np.float32)
    got = blend_weights(w, clamp=False, alpha_weight=False)
    np.testing.assert_array_equal(got, np.array([[[0.0, 1.0, 0.0], [1.5, -0.25, 0.5]]], np.float32))


def test_in_place_blend_of_a_frame_taller_than_a_strip():
    # 2048 x 4 float32 channels: a strip of the blend is 16 rows, so 40 rows take three strips.
    rng = np.random.default_rng(5)
    t0, t1, w = (rng.random((40, 2048, 4), dtype=np.float32) for _ in range(3))
    expected = t0.astype(np.float64) + w * (t1.astype(np.float64) - t0)
    out = composite(t0, t1, w, out=t0)
    assert out is t0
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-6)
