"""Hypothesis strategies: random valid filters and chains."""

from __future__ import annotations

from hypothesis import assume
from hypothesis import strategies as st

from bary_comp import filters as F
from bary_comp.filters import FilterError


def _value(p):
    if p.type == "float":
        lo, hi = p.range
        return st.one_of(
            st.floats(lo, hi, allow_nan=False, allow_infinity=False),
            st.sampled_from([lo, hi, p.default]),
        )
    if p.type == "int":
        return st.integers(int(p.range[0]), int(p.range[1]))
    if p.type == "bool":
        return st.booleans()
    if p.type == "str":
        return st.sampled_from(p.choices)
    if p.type == "path":
        return st.just("")
    lo, hi = p.range
    n0, n1 = p.length
    return st.lists(st.floats(lo, hi, allow_nan=False), min_size=n0, max_size=n1).map(tuple)


@st.composite
def filters_(draw, cls=None):
    cls = cls or draw(st.sampled_from(F.FILTER_CLASSES))
    kwargs = {}
    ps = F.params_of(cls)
    if cls is F.Ramp:  # stops sorted, one value per stop
        n = draw(st.integers(2, 8))
        stops = sorted(draw(st.lists(st.floats(0.0, 1.0, allow_nan=False), min_size=n, max_size=n)))
        values = draw(st.lists(st.floats(-1.0, 2.0, allow_nan=False), min_size=n, max_size=n))
        return F.Ramp(tuple(stops), tuple(values))
    for p in ps:
        if draw(st.booleans()):
            kwargs[p.name] = draw(_value(p))
    try:
        return cls(**kwargs)
    except FilterError:
        assume(False)


chains = st.lists(filters_(), min_size=0, max_size=5).map(F.Chain)
