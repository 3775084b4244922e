"""Filtergraph parsing: syntax, typing, errors, round trip and fuzz (hypothesis)."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bary_comp import filters as F
from bary_comp.filters import Blur, Chain, Dither, FilterError, Hue, Invert, Ramp, parse
from tests.filters.strategies import chains, filters_


def test_basic_syntax():
    assert parse("hue=30") == Chain([Hue(30.0)])
    assert parse("hue=shift_deg=30:space=hsv") == Chain([Hue(30.0, "hsv")])
    assert parse("hue=30:hsv") == Chain([Hue(30.0, "hsv")])
    assert parse(" blur = 2 : kind = box , invert ") == Chain([Blur(2.0, "box"), Invert()])
    assert parse("dither=method=floyd-steinberg:levels=4:dot_px=3") == Chain([Dither("floyd-steinberg", 4, 3)])
    assert parse("ramp=0/0.2/0.5/1:values=0/0.1/0.9/1") == Chain([Ramp((0.0, 0.2, 0.5, 1.0), (0.0, 0.1, 0.9, 1.0))])
    assert parse("") == Chain() and parse("   ") == Chain()
    assert parse("hue=1e1") == Chain([Hue(10.0)]) and parse("hue=-.5") == Chain([Hue(-0.5)])


def test_presets_expand_inside_chains():
    c = parse("greenish,blur=1,soft")
    assert c == F.preset("greenish") + [Blur(1.0)] + F.preset("soft")


@pytest.mark.parametrize(
    "text,match",
    [
        ("nope", "unknown filter 'nope'.*valid filters: hue"),
        ("hue=foo=1", "hue: unknown option 'foo'; options: shift_deg, space"),
        ("hue=abc", "hue: option shift_deg='abc' is invalid"),
        ("hue=nan", "shift_deg='nan'.*not a number"),
        ("hue=inf", "shift_deg='inf'"),
        ("hue=1e999", "shift_deg='1e999'.*not finite"),
        ("blur=1e9", r"sigma_px='1e9'.*out of range.*\[0.0, 256.0\]"),
        ("blur=-1", "out of range"),
        ("blur=2:kind=gauss", "kind='gauss'.*one of gaussian, box"),
        ("dither=levels=2.5", "levels='2.5'.*not an integer"),
        ("dither=levels=1", "levels='1'.*out of range"),
        ("dither=seed=99999999999999999999999", "not an integer"),
        ("hue=1:hsv:3", "too many positional"),
        ("hue=space=hsv:30", "positional value '30' after key=value"),
        ("hue=1:shift_deg=2", "given twice"),
        ("invert=1", "invert: too many positional"),
        ("hue=", "empty option list"),
        ("hue,,invert", "empty filter at position 2"),
        ("soft=3", "preset soft takes no options"),
        ("=3", "missing filter name"),
        ("ramp=0/1:values=0/1/2", "values"),
        ("ramp=0/x", "stops=.x. is invalid .not a number"),
        ("levels=in_black=0.6:in_white=0.5", "in_white"),
        ("hue=1_0", "not a number"),
    ],
)
def test_errors_say_what_is_valid(text, match):
    with pytest.raises(FilterError, match=match):
        parse(text)


def test_non_string_input():
    with pytest.raises(FilterError):
        parse(None)  # type: ignore[arg-type]


@given(chains)
@settings(max_examples=150, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
def test_round_trip(chain):
    text = str(chain)
    assert parse(text) == chain
    assert str(parse(text)) == text


@given(filters_())
@settings(max_examples=100, deadline=None, database=None)
def test_filter_round_trip_values_exact(f):
    (g,) = parse(str(f))
    for p in F.params_of(type(f)):
        a, b = getattr(f, p.name), getattr(g, p.name)
        assert a == b and type(a) is type(b)
        if p.type == "float":
            assert math.copysign(1.0, a) == math.copysign(1.0, b) or a == 0.0


_TOKENS = st.sampled_from(
    list(F.REGISTRY)
    + list(F.PRESETS)
    + [p.name for c in F.FILTER_CLASSES for p in F.params_of(c)]
    + [
        "=",
        ":",
        ",",
        "/",
        " ",
        "1",
        "-2.5",
        "1e999",
        "nan",
        "inf",
        "1e-3",
        "0",
        "hsv",
        "box",
        "true",
        "'",
        '"',
        "[",
        "]",
        ";",
        "\n",
        "\x00",
        "é",
        "__import__('os')",
    ]
)


@given(st.one_of(st.text(max_size=60), st.lists(_TOKENS, max_size=14).map("".join)))
@settings(max_examples=400, deadline=None, database=None)
def test_fuzz_parses_or_filter_error(text):
    try:
        chain = parse(text)
    except FilterError as exc:
        assert str(exc)
    else:
        assert isinstance(chain, Chain)
        assert parse(str(chain)) == chain
