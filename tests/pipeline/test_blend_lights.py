"""Several lights over one base: limit_weights and composite_lights against float64 references
written from the formulas, and the laws of issue 12 (hypothesis)."""

import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from bary_comp.pipeline.blend import blend_weights, composite, composite_lights, limit_weights
from tests.pipeline.lights_refs import policy_weights

SHAPE = (3, 4, 3)
values = st.floats(-4, 4, width=32)
raw_weights = st.floats(-1, 2, width=32)


def images(shape=SHAPE, elements=values):
    return hnp.arrays(np.float32, shape, elements=elements)


def light_sets(min_lights=1, max_lights=4, weight_elements=raw_weights):
    """(base, paintings, weights) with each weight of 1 or 3 channels."""

    @st.composite
    def build(draw):
        k = draw(st.integers(min_lights, max_lights))
        base = draw(images())
        paintings = [draw(images()) for _ in range(k)]
        weights = [draw(images(SHAPE[:2] + (draw(st.sampled_from([1, 3])),), weight_elements)) for _ in range(k)]
        return base, paintings, weights

    return build()


def reference_lights(base, paintings, weights):
    """C = T0 + sum_i W_i (T1_i - T0), per pixel and channel, in float64."""
    t0 = base.astype(np.float64)
    c = t0.copy()
    for p, w in zip(paintings, weights):
        c += policy_weights(w) * (p.astype(np.float64) - t0)
    return c


def reference_normalize(weights):
    """Each weight clamped to [0, 1], then every pixel's and channel's weights divided by their
    sum where it is over 1, one pixel at a time."""
    clamped = [np.clip(policy_weights(w), 0.0, 1.0) for w in weights]
    h, width = clamped[0].shape[:2]
    channels = max(w.shape[2] for w in clamped)
    out = [np.zeros((h, width, channels)) for _ in clamped]
    for y in range(h):
        for x in range(width):
            for c in range(channels):
                ws = [w[y, x, min(c, w.shape[2] - 1)] for w in clamped]
                total = sum(ws)
                for o, v in zip(out, ws):
                    o[y, x, c] = v / total if total > 1 else v
    return out


def tolerance(*arrays):
    """Rounding of a few float32 operations on values of this size."""
    scale = max(1.0, *(float(np.max(np.abs(a))) for a in arrays))
    return 8 * len(arrays) * np.finfo(np.float32).eps * scale


# -- references --------------------------------------------------------------------------


@given(light_sets())
@settings(max_examples=60, deadline=None)
def test_lights_match_the_formula(lights):
    base, paintings, weights = lights
    got = composite_lights(base, paintings, weights)
    assert got.dtype == np.float32 and got.shape == base.shape
    want = reference_lights(base, paintings, weights)
    np.testing.assert_allclose(got, want, rtol=0, atol=tolerance(base, *paintings, want) * 4)


@given(light_sets())
@settings(max_examples=60, deadline=None)
def test_normalize_matches_the_formula(lights):
    _, _, weights = lights
    got = limit_weights(weights, "normalize")
    want = reference_normalize(weights)
    assert len(got) == len(weights)
    for g, w in zip(got, want):
        assert g.dtype == np.float32 and g.shape == w.shape
        np.testing.assert_allclose(g, w, rtol=4e-7, atol=1e-7)


@pytest.mark.parametrize("policy", ["clamp", "free"])
def test_clamp_and_free_return_the_weights_as_they_are(policy):
    rng = np.random.default_rng(1)
    weights = [rng.uniform(-1, 3, (4, 5, 1)).astype(np.float32) for _ in range(3)]
    weights[0][0, 0, 0] = np.nan
    got = limit_weights(weights, policy)
    assert len(got) == 3 and all(g is w for g, w in zip(got, weights))


@pytest.mark.cpu_levels
def test_one_light_under_normalize_is_its_clamped_weight_bit_for_bit():
    rng = np.random.default_rng(2)
    w = blend_weights(rng.uniform(-0.5, 1.5, (6, 7, 3)).astype(np.float32), clamp=True, alpha_weight=True)
    (got,) = limit_weights([w], "normalize")
    np.testing.assert_array_equal(got, w)
    assert got is not w  # a new array: the caller's weight (maybe a cached frame) stays


def test_normalize_gives_weights_that_sum_to_one_where_they_summed_past_it():
    w = np.array([[[0.75], [0.25]]], np.float32)
    v = np.array([[[0.75], [0.5]]], np.float32)
    a, b = limit_weights([w, v], "normalize")
    np.testing.assert_allclose(a[0, :, 0], [0.5, 0.25], rtol=1e-7)
    np.testing.assert_allclose(b[0, :, 0], [0.5, 0.5], rtol=1e-7)


def test_a_grey_weight_beside_colour_weights_gets_their_channels():
    grey = np.full((2, 2, 1), 0.5, np.float32)
    colour = np.zeros((2, 2, 3), np.float32)
    colour[..., 0] = 1.0
    g, c = limit_weights([grey, colour], "normalize")
    assert g.shape == c.shape == (2, 2, 3)
    np.testing.assert_allclose(g[0, 0], [0.5 / 1.5, 0.5, 0.5], rtol=1e-7)
    np.testing.assert_allclose(c[0, 0], [1.0 / 1.5, 0.0, 0.0], rtol=1e-7)


# -- laws --------------------------------------------------------------------------------


@pytest.mark.cpu_levels
@given(light_sets(1, 1, st.floats(-3, 3, width=32)))
@settings(max_examples=100, deadline=None)
def test_one_light_is_composite_bit_for_bit(lights):
    base, (painting,), (w,) = lights
    np.testing.assert_array_equal(composite_lights(base, [painting], [w]), composite(base, painting, w))


@pytest.mark.cpu_levels
@given(light_sets(1, 1, st.floats(0, 1, width=32)))
@settings(max_examples=50, deadline=None)
def test_one_light_through_the_policy_is_composite_bit_for_bit(lights):
    base, (painting,), (w,) = lights
    for policy in ("normalize", "clamp", "free"):
        (limited,) = limit_weights([w], policy)
        np.testing.assert_array_equal(composite_lights(base, [painting], [limited]), composite(base, painting, w))


@given(images(), st.lists(images(SHAPE[:2] + (1,), st.floats(-1e6, 1e6, width=32)), min_size=1, max_size=4))
@settings(max_examples=50, deadline=None)
def test_equal_paintings_give_that_painting_whatever_the_weights(painting, weights):
    got = composite_lights(painting, [painting.copy() for _ in weights], weights)
    np.testing.assert_array_equal(got, painting)


@given(light_sets(weight_elements=st.floats(-2, 3, width=32)))
@settings(max_examples=80, deadline=None)
def test_under_normalize_every_channel_stays_inside_the_box_of_the_paintings(lights):
    base, paintings, weights = lights
    limited = limit_weights([blend_weights(w, clamp=True, alpha_weight=False) for w in weights], "normalize")
    got = composite_lights(base, paintings, limited)
    lo = np.minimum.reduce([base, *paintings])
    hi = np.maximum.reduce([base, *paintings])
    slack = tolerance(base, *paintings)
    assert np.all(got >= lo - slack) and np.all(got <= hi + slack)


@given(light_sets(2, 4), st.randoms(use_true_random=False))
@settings(max_examples=60, deadline=None)
def test_the_order_of_the_lights_does_not_matter(lights, random):
    base, paintings, weights = lights
    order = list(range(len(paintings)))
    random.shuffle(order)
    for policy in ("normalize", "free"):
        limited = limit_weights(weights, policy)
        want = composite_lights(base, paintings, limited)
        shuffled = limit_weights([weights[i] for i in order], policy)
        got = composite_lights(base, [paintings[i] for i in order], shuffled)
        np.testing.assert_allclose(got, want, rtol=0, atol=tolerance(base, *paintings) * 4)


@given(light_sets())
@settings(max_examples=50, deadline=None)
def test_all_weights_zero_give_the_base_exactly(lights):
    base, paintings, weights = lights
    zeros = [np.zeros_like(w) for w in weights]
    np.testing.assert_array_equal(composite_lights(base, paintings, zeros), base)
    np.testing.assert_array_equal(composite_lights(base, paintings, limit_weights(zeros, "normalize")), base)


specials = st.sampled_from([np.nan, np.inf, -np.inf])


@given(light_sets(weight_elements=st.floats(-1, 2, width=32)), st.data())
@settings(max_examples=60, deadline=None)
def test_nan_and_inf_in_any_weight_follow_the_w_policy(lights, data):
    """A NaN weight counts as 0, +Inf as 1, -Inf as 0, as blend_weights makes them."""
    base, paintings, weights = lights
    i = data.draw(st.integers(0, len(weights) - 1))
    y, x, c = (data.draw(st.integers(0, n - 1)) for n in weights[i].shape)
    broken = [w.copy() for w in weights]
    broken[i][y, x, c] = data.draw(specials)
    replaced = [policy_weights(w).astype(np.float32) for w in broken]
    np.testing.assert_array_equal(
        composite_lights(base, paintings, broken), composite_lights(base, paintings, replaced)
    )
    for got, want in zip(limit_weights(broken, "normalize"), limit_weights(replaced, "normalize")):
        np.testing.assert_array_equal(got, want)


def test_finite_weights_of_a_huge_range_are_kept():
    # The largest float32 values on both sides: their range overflows, and that must change nothing.
    big = np.finfo(np.float32).max
    w = np.array([[[big], [-big], [0.25]]], np.float32)
    base, painting = np.zeros((1, 3, 3), np.float32), np.zeros((1, 3, 3), np.float32)
    painting[0, 2] = 1.0
    (limited,) = limit_weights([w], "normalize")
    np.testing.assert_array_equal(limited, [[[1.0], [0.0], [0.25]]])
    np.testing.assert_array_equal(composite_lights(base, [painting], [w])[0, 2], [0.25] * 3)


@pytest.mark.parametrize("special", [np.nan, np.inf, -np.inf])
def test_nan_and_inf_in_a_painting_stay_where_they_are(special):
    base = np.zeros((2, 2, 3), np.float32)
    paintings = [np.ones((2, 2, 3), np.float32), np.full((2, 2, 3), 2.0, np.float32)]
    weights = [np.full((2, 2, 1), 0.25, np.float32)] * 2
    paintings[1][1, 0, 2] = special
    got = composite_lights(base, paintings, weights)
    assert not np.isfinite(got[1, 0, 2])
    assert np.isfinite(np.delete(got.reshape(-1), np.ravel_multi_index((1, 0, 2), got.shape))).all()


# -- strips, aliasing, memory, bad input ---------------------------------------------------


@pytest.mark.parametrize("target", ["base", "painting", "weight", "new"])
def test_out_may_be_any_input_of_a_frame_taller_than_a_strip(target):
    # 2048 x 4 float32 channels: a strip is 16 rows, so 40 rows take three strips, the last short.
    rng = np.random.default_rng(5)
    base = rng.random((40, 2048, 4), dtype=np.float32)
    paintings = [rng.random((40, 2048, 4), dtype=np.float32) for _ in range(3)]
    weights = [rng.random((40, 2048, 4), dtype=np.float32) * 0.3 for _ in range(3)]
    want = reference_lights(base, paintings, weights)
    out = {"base": base, "painting": paintings[1], "weight": weights[2], "new": None}[target]
    got = composite_lights(base, paintings, weights, out=out)
    assert out is None or got is out
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-6)


def test_no_frame_sized_temporaries():
    rng = np.random.default_rng(6)
    shape = (300, 2048, 4)
    base = rng.random(shape, dtype=np.float32)
    paintings = [rng.random(shape, dtype=np.float32) for _ in range(4)]
    weights = [rng.random(shape[:2] + (1,), dtype=np.float32) for _ in range(4)]
    out = np.empty(shape, np.float32)
    tracemalloc.start()
    try:
        composite_lights(base, paintings, weights, out=out)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < base.nbytes / 2


def test_rejects_bad_shapes_and_dtypes():
    a = np.zeros((2, 2, 3), np.float32)
    w = np.zeros((2, 2, 1), np.float32)
    with pytest.raises(ValueError, match="one weight per painting"):
        composite_lights(a, [a, a], [w])
    with pytest.raises(ValueError, match="one weight per painting"):
        composite_lights(a, [], [])
    with pytest.raises(ValueError, match="differs in shape"):
        composite_lights(a, [np.zeros((2, 3, 3), np.float32)], [w])
    with pytest.raises(ValueError, match="does not fit"):
        composite_lights(a, [a], [np.zeros((2, 2, 2), np.float32)])
    with pytest.raises(TypeError):
        composite_lights(a, [a.astype(np.float64)], [w])
    with pytest.raises(TypeError):
        limit_weights([w.astype(np.float16)], "normalize")
    with pytest.raises(ValueError):
        limit_weights([w], "most")
    with pytest.raises(ValueError, match="out must be"):
        composite_lights(a, [a], [w], out=np.zeros((2, 2, 4), np.float32))
