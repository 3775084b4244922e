"""Laws every filter obeys: identity settings, dtype/shape rules, no in-place change, NaN/Inf."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest

from bary_comp import filters as F
from bary_comp.filters import FilterError, FrameContext
from tests.filters.helpers import EXAMPLES, IDENTITIES, POINTWISE, all_examples, all_identities, smooth


def test_every_filter_has_examples_and_metadata():
    assert set(EXAMPLES) == set(F.REGISTRY)
    for name, cls in F.REGISTRY.items():
        assert cls.name == name
        assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen
        doc = inspect.getdoc(cls)
        assert doc and "identity" in doc.lower() and "colour space" in doc.lower(), name
        assert cls.colour_space and cls.identity
        for f in dataclasses.fields(cls):
            assert "param" in f.metadata, (name, f.name)


@pytest.mark.parametrize("f", list(all_identities()))
@pytest.mark.parametrize("channels", [1, 3])
def test_identity_settings(f, channels, ctx, rng):
    w = smooth(rng, c=channels)
    out = f(w, ctx)
    np.testing.assert_allclose(out, w, rtol=0, atol=2e-6)


@pytest.mark.parametrize("f", list(all_examples()))
@pytest.mark.parametrize("channels", [1, 3])
def test_shape_dtype_and_input_untouched(f, channels, ctx, rng):
    w = smooth(rng, c=channels)
    before = w.copy()
    out = f(w, ctx)
    assert out.dtype == np.float32 and out.shape == w.shape
    assert out.flags.writeable and out.flags.c_contiguous
    assert not np.shares_memory(out, w)
    np.testing.assert_array_equal(w, before)
    assert np.isfinite(out).all()


@pytest.mark.parametrize("f", list(all_examples()))
def test_float64_accepted_float32_returned(f, rng):
    w = smooth(rng)
    out64 = f(w.astype(np.float64))
    assert out64.dtype == np.float32
    np.testing.assert_allclose(out64, f(w), atol=1e-6)


@pytest.mark.parametrize("cls", list(F.FILTER_CLASSES), ids=lambda c: c.name)
@pytest.mark.parametrize(
    "bad",
    [
        np.zeros((8, 8, 3), dtype=np.uint8),
        np.zeros((8, 8, 3), dtype=np.int32),
        np.zeros((8, 8, 3), dtype=bool),
        np.zeros((8, 8), dtype=np.float32),
        np.zeros((8, 8, 2), dtype=np.float32),
        np.zeros((8, 8, 4), dtype=np.float32),
        np.zeros((0, 8, 3), dtype=np.float32),
        [[0.5]],
    ],
    ids=["u8", "i32", "bool", "2d", "2ch", "4ch", "empty", "list"],
)
def test_rejects_non_float_or_bad_shape(cls, bad):
    with pytest.raises(FilterError, match=cls.name):
        cls()(bad)


@pytest.mark.parametrize("f", list(all_examples()))
@pytest.mark.parametrize("channels", [1, 3])
def test_nan_inf_input(f, channels, ctx, rng):
    """No exception, no warning (filterwarnings=error), finite pixels stay finite."""
    w = smooth(rng, c=channels)
    bad = w.copy()
    bad[5, 7] = np.nan
    bad[20, 30, 0] = np.inf
    bad[40, 50, -1] = -np.inf
    nb = {o: bad for o in (-2, -1, 1, 2)}
    c = FrameContext(frame=ctx.frame, blend_space=ctx.blend_space, neighbours=nb)
    out = f(bad, c)
    assert out.shape == w.shape and out.dtype == np.float32
    finite_px = np.isfinite(bad).all(axis=2)
    assert np.isfinite(out[finite_px]).all()
    if f.name in POINTWISE:
        # Local: the other pixels are exactly what they are without the bad ones.
        ref = f(w, c)
        np.testing.assert_array_equal(out[finite_px], ref[finite_px])
    # NaN stays in its own pixel (documented propagation of every filter).
    assert np.isnan(out[5, 7]).all()


def test_invalid_context_blend_space(rng):
    with pytest.raises(FilterError, match="blend_space"):
        F.Gamma(gamma=2.0)(smooth(rng), FrameContext(blend_space="log"))  # type: ignore[arg-type]


@pytest.mark.parametrize("cls", list(F.FILTER_CLASSES), ids=lambda c: c.name)
def test_function_twin_matches_class(cls, rng):
    twin = getattr(F, cls.name)
    sig = inspect.signature(twin)
    params = list(sig.parameters.values())
    assert params[0].name == "w"
    assert sig.parameters["ctx"].kind is inspect.Parameter.KEYWORD_ONLY
    fields = [p for p in F.params_of(cls)]
    assert [p.name for p in params[1:-1]] == [p.name for p in fields]
    for p in fields:
        assert sig.parameters[p.name].default == p.default, (cls.name, p.name)
    w = smooth(rng)
    example = EXAMPLES[cls.name][0]
    kwargs = {p.name: getattr(example, p.name) for p in fields}
    ctx = FrameContext(frame=3)
    np.testing.assert_array_equal(twin(w, **kwargs, ctx=ctx), example(w, ctx))


def test_identities_cover_documented_filters():
    assert set(IDENTITIES) | {"dither", "halftone", "invert"} == set(F.REGISTRY)


@pytest.mark.parametrize("f", list(all_examples()))
def test_filters_pickle_and_hash(f):
    import pickle

    g = pickle.loads(pickle.dumps(f))
    assert g == f and hash(g) == hash(f)


def test_every_numeric_parameter_has_a_sane_bounded_range():
    import math

    for cls in F.FILTER_CLASSES:
        for p in F.params_of(cls):
            if p.type in ("int", "float", "floats"):
                lo, hi = p.range
                assert math.isfinite(lo) and math.isfinite(hi) and lo < hi, (cls.name, p.name)
                assert hi - lo <= 2**32, (cls.name, p.name)
                if p.type != "floats":
                    assert lo <= p.default <= hi
            if p.type == "str":
                assert p.default in p.choices
            assert p.doc and (p.unit or p.type in ("str", "bool", "path") or p.name == "seed"), (cls.name, p.name)
