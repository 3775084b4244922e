import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from bary_comp.pipeline.blend import composite

floats = st.floats(-4, 4, width=32, allow_nan=False)


def arrays(shape):
    return hnp.arrays(np.float32, shape, elements=floats)


@given(arrays((3, 4, 3)), arrays((3, 4, 3)))
@settings(max_examples=50, deadline=None)
def test_w0_gives_t0_and_w1_gives_t1(t0, t1):
    zeros = np.zeros((3, 4, 1), np.float32)
    np.testing.assert_array_equal(composite(t0, t1, zeros), t0)
    np.testing.assert_allclose(composite(t0, t1, zeros + 1), t1, rtol=0, atol=1e-5)


@given(arrays((3, 4, 3)), arrays((3, 4, 3)), hnp.arrays(np.float32, (3, 4, 3), elements=st.floats(0, 1, width=32)))
@settings(max_examples=50, deadline=None)
def test_matches_the_formula_and_stays_between(t0, t1, w):
    c = composite(t0, t1, w)
    np.testing.assert_allclose(c, t1.astype(np.float64) * w + t0 * (1.0 - w.astype(np.float64)), atol=1e-5)
    lo, hi = np.minimum(t0, t1), np.maximum(t0, t1)
    assert np.all(c >= lo - 1e-5) and np.all(c <= hi + 1e-5)


def test_channels_are_independent():
    rng = np.random.default_rng(1)
    t0, t1 = rng.random((2, 5, 6, 3), dtype=np.float32)
    w = np.zeros((5, 6, 3), np.float32)
    w[..., 1] = 1
    c = composite(t0, t1, w)
    np.testing.assert_array_equal(c[..., 0], t0[..., 0])
    np.testing.assert_allclose(c[..., 1], t1[..., 1], atol=1e-6)
    np.testing.assert_array_equal(c[..., 2], t0[..., 2])


def test_one_channel_w_applies_to_all():
    rng = np.random.default_rng(2)
    t0, t1 = rng.random((2, 4, 4, 3), dtype=np.float32)
    w1 = rng.random((4, 4, 1), dtype=np.float32)
    np.testing.assert_allclose(composite(t0, t1, w1), composite(t0, t1, np.repeat(w1, 3, axis=2)), atol=1e-7)


@pytest.mark.parametrize("target", ["t0", "t1", "w", "new"])
def test_out_may_alias_any_input(target):
    rng = np.random.default_rng(3)
    t0, t1, w = rng.random((3, 4, 4, 3), dtype=np.float32)
    expected = composite(t0.copy(), t1.copy(), w.copy())
    arrays_ = {"t0": t0, "t1": t1, "w": w, "new": np.empty_like(t0)}
    out = arrays_[target]
    result = composite(t0, t1, w, out=out)
    assert result is out
    np.testing.assert_allclose(result, expected, atol=1e-7)


def test_hdr_values_pass_through():
    # W = 0.2, not 0.5: swapping T0 and T1 must change the result.
    t0 = np.full((2, 2, 3), 10.0, np.float32)
    t1 = np.full((2, 2, 3), 1000.0, np.float32)
    w = np.full((2, 2, 1), 0.2, np.float32)
    np.testing.assert_allclose(composite(t0, t1, w), 10.0 + 0.2 * 990.0, rtol=1e-6)


def test_extrapolation_is_not_clamped_here():
    t0 = np.full((1, 1, 3), 0.25, np.float32)
    t1 = np.array([[[4.0, 2.0, 0.5]]], np.float32)
    w = np.array([[[2.0, -0.5, 1.5]]], np.float32)
    want = t1.astype(np.float64) * w + t0 * (1.0 - w)  # (7.75, -0.625, 0.625)
    np.testing.assert_allclose(composite(t0, t1, w), want, rtol=1e-6)


@pytest.mark.parametrize("special", [np.nan, np.inf, -np.inf])
def test_nan_and_inf_stay_where_they_are(special):
    t0 = np.zeros((2, 2, 3), np.float32)
    t1 = np.ones((2, 2, 3), np.float32)
    w = np.full((2, 2, 1), 0.5, np.float32)
    t1[0, 0, 0] = special
    with np.errstate(invalid="ignore"):
        c = composite(t0, t1, w)
    assert not np.isfinite(c[0, 0, 0])
    assert np.isfinite(np.delete(c.reshape(-1), 0)).all()


def test_rejects_wrong_dtypes_and_shapes():
    a = np.zeros((2, 2, 3), np.float32)
    with pytest.raises(TypeError):
        composite(a.astype(np.float64), a, a)
    with pytest.raises(ValueError):
        composite(a, np.zeros((2, 3, 3), np.float32), a)
    with pytest.raises(ValueError):
        composite(a, a, np.zeros((2, 2, 2), np.float32))


@pytest.mark.parametrize("clamp", [True, False])
@pytest.mark.parametrize("alpha_weight", [True, False])
def test_weights_shortcuts_agree_with_the_general_path(clamp, alpha_weight):
    from bary_comp.pipeline.blend import blend_weights

    rng = np.random.default_rng(7)
    finite = (rng.random((6, 5, 3), dtype=np.float32) * 3 - 1).astype(np.float32)
    want = blend_weights(finite, clamp=clamp, alpha_weight=alpha_weight)
    np.testing.assert_array_equal(blend_weights(finite, clamp=clamp, alpha_weight=alpha_weight, finite=True), want)
    unit = rng.random((6, 5, 3), dtype=np.float32)
    want = blend_weights(unit, clamp=clamp, alpha_weight=alpha_weight)
    got = blend_weights(unit, clamp=clamp, alpha_weight=alpha_weight, finite=True, bounded=True)
    np.testing.assert_array_equal(got, want)
    if not alpha_weight:
        assert got is unit  # nothing to do: no copy
