"""The tonal ramp composite_ramp against float64 references written from the definitions (hat
functions through np.interp, Bernstein polynomials through math.comb), and the laws of issue 12
(hypothesis)."""

import math
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from bary_comp.pipeline.blend import composite, composite_ramp
from tests.pipeline.lights_refs import policy_weights

SHAPE = (3, 4, 3)
values = st.floats(-4, 4, width=32)
raw_weights = st.floats(-1, 2, width=32)
BASES = ["linear", "bernstein"]


def images(shape=SHAPE, elements=values):
    return hnp.arrays(np.float32, shape, elements=elements)


@st.composite
def knot_lists(draw, count):
    """``count`` increasing knots, float32 values, at least 0.05 apart."""
    start = draw(st.floats(-0.5, 0.5))
    gaps = draw(st.lists(st.floats(0.05, 1.0), min_size=count - 1, max_size=count - 1))
    return tuple(float(np.float32(k)) for k in np.cumsum([start, *gaps]))


@st.composite
def ramps(draw, w_elements=raw_weights, min_paintings=2, max_paintings=5):
    """(paintings, w, knots) with a W of 1 or 3 channels."""
    n = draw(st.integers(min_paintings, max_paintings))
    paintings = [draw(images()) for _ in range(n)]
    w = draw(images(SHAPE[:2] + (draw(st.sampled_from([1, 3])),), w_elements))
    return paintings, w, draw(knot_lists(n))


def end_extrapolation(w, knots, values):
    """The piecewise-linear function through (knots, values), continued along its first and
    last segments beyond the end knots."""
    inside = np.interp(w, knots, values)
    below = values[0] + (w - knots[0]) * (values[1] - values[0]) / (knots[1] - knots[0])
    above = values[-2] + (w - knots[-2]) * (values[-1] - values[-2]) / (knots[-1] - knots[-2])
    return np.where(w < knots[0], below, np.where(w > knots[-1], above, inside))


def hat(w, knots, k, clamp):
    """The hat function of knot k: 1 at knot k, 0 at the other knots, linear between."""
    unit = np.eye(len(knots))[k]
    return np.interp(w, knots, unit) if clamp else end_extrapolation(w, knots, unit)


def bernstein(w, knots, k, clamp):
    n = len(knots) - 1
    even = np.arange(n + 1) / n
    u = np.interp(w, knots, even) if clamp else end_extrapolation(w, knots, even)
    return math.comb(n, k) * u**k * (1 - u) ** (n - k)


def reference_ramp(paintings, w, knots, basis, clamp, *, magnitude=False):
    """sum_k B_k(W) P_k in float64; with ``magnitude`` also sum_k |B_k(W) P_k| (what the
    rounding of the float32 sum scales with)."""
    w = policy_weights(w)
    functions = {"linear": hat, "bernstein": bernstein}[basis]
    terms = [functions(w, knots, k, clamp) * p.astype(np.float64) for k, p in enumerate(paintings)]
    return (sum(terms), sum(np.abs(t) for t in terms)) if magnitude else sum(terms)


def tolerance(*arrays):
    scale = max(1.0, *(float(np.max(np.abs(a))) for a in arrays))
    return 16 * len(arrays) * np.finfo(np.float32).eps * scale


# -- references --------------------------------------------------------------------------


@pytest.mark.parametrize("clamp", [True, False])
@pytest.mark.parametrize("basis", BASES)
@given(ramp=ramps())
@settings(max_examples=60, deadline=None)
def test_ramp_matches_its_definition(ramp, basis, clamp):
    paintings, w, knots = ramp
    got = composite_ramp(paintings, w, knots, basis, clamp=clamp)
    assert got.dtype == np.float32 and got.shape == paintings[0].shape
    want, magnitude = reference_ramp(paintings, w, knots, basis, clamp, magnitude=True)
    # Extrapolated weights reach far past the end knots here: the error scales with the terms.
    slack = 16 * len(knots) * np.finfo(np.float32).eps * (magnitude + np.max(np.abs(paintings)))
    assert np.all(np.abs(got - want) <= slack), np.max(np.abs(got - want) - slack)


@pytest.mark.parametrize("basis", BASES)
@pytest.mark.parametrize("knots", [(0.0, 0.5, 1.0), (0.0, 1 / 3, 2 / 3, 1.0)])
def test_even_knots_on_a_frame_taller_than_a_strip(basis, knots):
    # 2048 x 4 float32 channels: a strip is 16 rows, so 40 rows take three strips, the last short.
    rng = np.random.default_rng(4)
    paintings = [rng.random((40, 2048, 4), dtype=np.float32) for _ in knots]
    w = rng.random((40, 2048, 4), dtype=np.float32)
    want = reference_ramp(paintings, w, knots, basis, True)
    np.testing.assert_allclose(composite_ramp(paintings, w, knots, basis, clamp=True), want, rtol=0, atol=2e-6)


def test_linear_ramp_values_by_hand():
    p = [np.full((1, 1, 1), v, np.float32) for v in (0.0, 10.0, 20.0)]
    w = np.array([[[0.2]]], np.float32)
    knots = (0.0, 0.4, 1.0)
    np.testing.assert_allclose(composite_ramp(p, w, knots, clamp=True), 5.0, rtol=1e-6)  # halfway to knot 1
    w[...] = 0.7  # halfway between knots 1 and 2
    np.testing.assert_allclose(composite_ramp(p, w, knots, clamp=True), 15.0, rtol=1e-6)
    w[...] = 1.3  # half a segment past the end
    np.testing.assert_allclose(composite_ramp(p, w, knots, clamp=False), 25.0, rtol=1e-6)
    np.testing.assert_allclose(composite_ramp(p, w, knots, clamp=True), 20.0, rtol=1e-6)
    w[...] = -0.2  # half a segment before the start
    np.testing.assert_allclose(composite_ramp(p, w, knots, clamp=False), -5.0, rtol=1e-6)


def test_bernstein_values_by_hand():
    # Three paintings 0, 1, 0 at even knots: B_1(u) = 2u(1-u), 0.5 at u = 0.5 (never 1).
    p = [np.full((1, 1, 1), v, np.float32) for v in (0.0, 1.0, 0.0)]
    w = np.array([[[0.5]]], np.float32)
    np.testing.assert_allclose(composite_ramp(p, w, (0.0, 0.5, 1.0), "bernstein", clamp=True), 0.5, rtol=1e-7)
    # Knots (0, 0.2, 1) map W = 0.2 to u = 0.5 and W = 0.6 to u = 0.75: 2 * 0.75 * 0.25.
    np.testing.assert_allclose(composite_ramp(p, w * 0.4, (0.0, 0.2, 1.0), "bernstein", clamp=True), 0.5, rtol=1e-6)
    np.testing.assert_allclose(composite_ramp(p, w * 1.2, (0.0, 0.2, 1.0), "bernstein", clamp=True), 0.375, rtol=1e-6)


# -- laws --------------------------------------------------------------------------------


@pytest.mark.cpu_levels
@pytest.mark.parametrize("basis", BASES)
@given(p0=images(), p1=images(), w=images(SHAPE[:2] + (1,), st.floats(-3, 3, width=32)), grey=st.booleans())
@settings(max_examples=60, deadline=None)
def test_two_paintings_at_0_and_1_are_composite_bit_for_bit(basis, p0, p1, w, grey):
    w = w if grey else np.repeat(w, 3, axis=2)
    want = composite(p0, p1, w)
    np.testing.assert_array_equal(composite_ramp([p0, p1], w, (0.0, 1.0), basis, clamp=False), want)
    inside = np.clip(w, 0, 1)
    want = composite(p0, p1, inside)
    np.testing.assert_array_equal(composite_ramp([p0, p1], inside, (0, 1), basis, clamp=True), want)
    np.testing.assert_array_equal(composite_ramp([p0, p1], w, (0, 1), basis, clamp=True), want)


@pytest.mark.parametrize("count", [3, 4, 6])
def test_bernstein_at_even_knots_blends_by_w_itself(count):
    """Evenly spaced knots leave W as it is: the ramp is de Casteljau's repeated blends by W,
    written here with composite, bit for bit (a W mapped through the knots' map instead
    differs in the last bit for about a fifth of these values)."""
    rng = np.random.default_rng(count)
    paintings = [rng.uniform(-1, 2, (64, 64, 3)).astype(np.float32) for _ in range(count)]
    w = rng.random((64, 64, 1), dtype=np.float32)
    level = paintings
    while len(level) > 1:
        level = [composite(a, b, w) for a, b in zip(level, level[1:])]
    got = composite_ramp(paintings, w, np.linspace(0, 1, count).tolist(), "bernstein", clamp=True)
    np.testing.assert_array_equal(got, level[0])


@pytest.mark.parametrize("clamp", [True, False])
@pytest.mark.parametrize("basis", BASES)
@given(painting=images(), count=st.integers(2, 5), data=st.data())
@settings(max_examples=40, deadline=None)
def test_equal_paintings_give_that_painting_whatever_the_weight(basis, clamp, painting, count, data):
    w = data.draw(images(SHAPE[:2] + (1,), st.floats(-1e6, 1e6, width=32)))
    knots = data.draw(knot_lists(count))
    got = composite_ramp([painting.copy() for _ in range(count)], w, knots, basis, clamp=clamp)
    np.testing.assert_array_equal(got, painting)


@pytest.mark.parametrize("basis", BASES)
@given(ramp=ramps(w_elements=st.floats(-3, 4, width=32)))
@settings(max_examples=60, deadline=None)
def test_clamped_ramp_stays_inside_the_box_of_the_paintings(basis, ramp):
    paintings, w, knots = ramp
    got = composite_ramp(paintings, w, knots, basis, clamp=True)
    slack = tolerance(*paintings)
    assert np.all(got >= np.minimum.reduce(paintings) - slack)
    assert np.all(got <= np.maximum.reduce(paintings) + slack)


@pytest.mark.parametrize("clamp", [True, False])
@given(ramp=ramps(), data=st.data())
@settings(max_examples=60, deadline=None)
def test_linear_ramp_at_a_knot_gives_the_knots_painting(clamp, ramp, data):
    paintings, w, knots = ramp
    k = data.draw(st.integers(0, len(knots) - 1))
    at_knot = np.full_like(w, knots[k])
    got = composite_ramp(paintings, at_knot, knots, "linear", clamp=clamp)
    np.testing.assert_allclose(got, paintings[k], rtol=0, atol=tolerance(*paintings[: k + 1]))
    if k == 0:  # the start is P0 plus nothing
        np.testing.assert_array_equal(got, paintings[0])


@pytest.mark.parametrize("clamp", [True, False])
@given(ramp=ramps(min_paintings=3))
@settings(max_examples=40, deadline=None)
def test_bernstein_ramp_gives_the_end_paintings_at_the_end_knots(clamp, ramp):
    paintings, w, knots = ramp
    first = composite_ramp(paintings, np.full_like(w, knots[0]), knots, "bernstein", clamp=clamp)
    np.testing.assert_array_equal(first, paintings[0])
    last = composite_ramp(paintings, np.full_like(w, knots[-1]), knots, "bernstein", clamp=clamp)
    np.testing.assert_allclose(last, paintings[-1], rtol=0, atol=tolerance(*paintings))


@pytest.mark.parametrize("clamp", [True, False])
@pytest.mark.parametrize("basis", BASES)
@given(ramp=ramps(), special=st.sampled_from([np.nan, np.inf, -np.inf]), data=st.data())
@settings(max_examples=40, deadline=None)
def test_nan_and_inf_in_the_weight_follow_the_w_policy(basis, clamp, ramp, special, data):
    """A NaN weight counts as 0, +Inf as 1, -Inf as 0, as blend_weights makes them."""
    paintings, w, knots = ramp
    y, x, c = (data.draw(st.integers(0, n - 1)) for n in w.shape)
    broken = w.copy()
    broken[y, x, c] = special
    replaced = policy_weights(broken).astype(np.float32)
    got = composite_ramp(paintings, broken, knots, basis, clamp=clamp)
    np.testing.assert_array_equal(got, composite_ramp(paintings, replaced, knots, basis, clamp=clamp))
    assert np.isfinite(got).all()


@pytest.mark.parametrize("basis", BASES)
@pytest.mark.parametrize("special", [np.nan, np.inf, -np.inf])
def test_nan_and_inf_in_a_painting_stay_where_they_are(basis, special):
    paintings = [np.full((2, 2, 3), v, np.float32) for v in (0.0, 1.0, 2.0)]
    paintings[1][0, 1, 1] = special
    w = np.full((2, 2, 1), 0.25, np.float32)
    got = composite_ramp(paintings, w, (0.0, 0.5, 1.0), basis, clamp=True)
    assert not np.isfinite(got[0, 1, 1])
    assert np.isfinite(np.delete(got.reshape(-1), np.ravel_multi_index((0, 1, 1), got.shape))).all()


# -- aliasing, memory, bad input -----------------------------------------------------------


@pytest.mark.parametrize("basis", BASES)
@pytest.mark.parametrize("target", ["first", "middle", "last", "w"])
def test_out_may_be_any_input(basis, target):
    rng = np.random.default_rng(3)
    paintings = [rng.random((40, 2048, 4), dtype=np.float32) for _ in range(3)]
    w = rng.random((40, 2048, 4), dtype=np.float32)
    knots = (0.0, 0.3, 1.0)
    want = composite_ramp([p.copy() for p in paintings], w.copy(), knots, basis, clamp=True)
    out = {"first": paintings[0], "middle": paintings[1], "last": paintings[2], "w": w}[target]
    got = composite_ramp(paintings, w, knots, basis, clamp=True, out=out)
    assert got is out
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("basis", BASES)
def test_no_frame_sized_temporaries(basis):
    rng = np.random.default_rng(8)
    shape = (300, 2048, 4)
    paintings = [rng.random(shape, dtype=np.float32) for _ in range(4)]
    w = rng.random(shape[:2] + (1,), dtype=np.float32)
    w[0, 0, 0] = np.nan  # the policy's copy of W is a strip too
    out = np.empty(shape, np.float32)
    tracemalloc.start()
    try:
        composite_ramp(paintings, w, (0.0, 0.2, 0.7, 1.0), basis, clamp=True, out=out)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < paintings[0].nbytes / 2


def test_rejects_bad_ramps():
    a = np.zeros((2, 2, 3), np.float32)
    w = np.zeros((2, 2, 1), np.float32)
    with pytest.raises(ValueError, match="at least two paintings"):
        composite_ramp([a], w, (0.0,), clamp=True)
    with pytest.raises(ValueError, match="need 3 knots"):
        composite_ramp([a, a, a], w, (0.0, 1.0), clamp=True)
    for knots in [(0.0, 0.5, 0.5), (0.0, 0.7, 0.4), (0.0, float("nan"), 1.0), (0.0, 1.0, float("inf"))]:
        with pytest.raises(ValueError, match="strictly increasing"):
            composite_ramp([a, a, a], w, knots, clamp=True)
    with pytest.raises(ValueError, match="float32"):
        composite_ramp([a, a], w, (1.0, 1.0 + 1e-9), clamp=True)
    with pytest.raises(ValueError):
        composite_ramp([a, a], w, (0.0, 1.0), "cubic", clamp=True)
    with pytest.raises(ValueError, match="differs in shape"):
        composite_ramp([a, np.zeros((2, 2, 4), np.float32)], w, (0.0, 1.0), clamp=True)
    with pytest.raises(ValueError, match="does not fit"):
        composite_ramp([a, a], np.zeros((2, 2, 2), np.float32), (0.0, 1.0), clamp=True)
    with pytest.raises(TypeError):
        composite_ramp([a, a], w.astype(np.float64), (0.0, 1.0), clamp=True)
