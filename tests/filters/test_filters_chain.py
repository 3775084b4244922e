"""Chain: construction, operators, equality, radius, printing, calling."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.filters import Blur, Chain, FilterError, FrameContext, Hue, Invert, Temporal, parse
from tests.filters.helpers import smooth


def test_construction_and_operators():
    a = Chain([Hue(45.0), Blur(1.0)])
    b = Chain([Invert()])
    assert len(a) == 2 and list(a) == [Hue(45.0), Blur(1.0)]
    assert a + b == Chain([Hue(45.0), Blur(1.0), Invert()])
    assert a + [Invert()] == a + b == a + Invert()
    assert [Invert()] + a == Chain([Invert(), Hue(45.0), Blur(1.0)])
    assert Chain() == Chain([]) and len(Chain()) == 0
    assert Chain(a) == a and a[0] == Hue(45.0) and a[1:] == Chain([Blur(1.0)])
    assert a != Chain([Hue(46.0), Blur(1.0)])
    assert hash(a) == hash(Chain([Hue(45.0), Blur(1.0)]))
    with pytest.raises(FilterError):
        Chain(["hue"])  # type: ignore[list-item]
    with pytest.raises(TypeError):
        a + 3  # type: ignore[operator]
    with pytest.raises(AttributeError):
        a.filters = ()  # type: ignore[misc]


def test_filters_are_frozen_and_validated():
    h = Hue(10.0)
    with pytest.raises(AttributeError):
        h.shift_deg = 3.0  # type: ignore[misc]
    assert Hue(10) == Hue(10.0) and isinstance(Hue(10).shift_deg, float)
    for bad in (float("nan"), float("inf"), 1e9, "10", True, None):
        with pytest.raises(FilterError, match="hue: option shift_deg="):
            Hue(bad)  # type: ignore[arg-type]


def test_radius_frames_sums():
    c = Chain([Temporal(2), Blur(1.0), Temporal(3)])
    assert c.radius_frames == 5
    assert Chain([Blur(1.0)]).radius_frames == 0


def test_str_is_the_filtergraph():
    c = Chain([Hue(45.0), Blur(2.0, kind="guided", eps=0.01), Invert()])
    assert str(c) == "hue=shift_deg=45.0,blur=kind=guided:eps=0.01,invert"
    assert parse(str(c)) == c
    assert str(Chain()) == ""


def test_call_applies_in_order(rng):
    w = smooth(rng)
    c = Chain([Hue(45.0), Blur(1.5), Invert()])
    ctx = FrameContext(frame=2, blend_space="display")
    np.testing.assert_array_equal(c(w, ctx), Invert()(Blur(1.5)(Hue(45.0)(w, ctx), ctx), ctx))
    empty = Chain()(w)
    np.testing.assert_array_equal(empty, w)
    assert empty is not w and empty.dtype == np.float32
