"""The --object option shared by the proxy and scene stages, and the same keys as custom properties."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from bary_comp.errors import UsageError
from bary_comp.objects import (
    Motion,
    ObjectSettings,
    Shape,
    check_names,
    parse_object_option,
    parse_object_options,
    settings_from_properties,
    settings_of,
)


def test_name_ends_at_the_first_colon_and_keys_parse():
    name, s = parse_object_option("water:shape=ground:reflection=0.6:ior=1.33:colour=0.8,0.9,1")
    assert name == "water"
    assert s == ObjectSettings(reflection=0.6, ior=1.33, colour=(0.8, 0.9, 1.0), shape=Shape.GROUND)


def test_one_grey_is_three_channels_and_flags_read_words():
    _, s = parse_object_option("vase:colour=0.5:fresnel=yes:motion=sway:amplitude_px=2:period_frames=48")
    assert s.colour == (0.5, 0.5, 0.5) and s.fresnel is True and s.motion is Motion.SWAY
    assert s.amplitude_px == 2.0 and s.period_frames == 48.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("vase", "expected NAME:key=value"),
        ("vase:", "expected NAME:key=value"),
        (":reflection=1", "expected NAME:key=value"),
        ("vase:reflection", "is not key=value"),
        ("vase:shine=1", "unknown key 'shine'; the keys are reflection"),
        ("vase:reflection=1.5", r"reflection must be in \[0, 1\], not 1.5"),
        ("vase:transmission=-0.1", r"transmission must be in \[0, 1\]"),
        ("vase:ior=0", "ior must be > 0, not 0"),
        ("vase:ior=-1", "ior must be > 0"),
        ("vase:ior=nan", "ior must be finite"),
        ("vase:reflection=inf", "reflection must be finite"),
        ("vase:reflection=shiny", "reflection must be a number, not 'shiny'"),
        ("vase:colour=1,2", "one grey or three linear values"),
        ("vase:colour=-1,0,0", "colour must be >= 0"),
        ("vase:shape=cube", "shape must be one of inflate, flat, ground, not 'cube'"),
        ("vase:fresnel=maybe", "fresnel must be true or false"),
        ("vase:ior=1.2:ior=1.3", "ior is given twice"),
        ("vase:period_frames=0", "period_frames must be > 0"),
    ],
)
def test_bad_words_name_the_option_and_the_key(text, message):
    with pytest.raises(UsageError, match=message) as info:
        parse_object_option(text)
    assert f"--object {text!r}" in str(info.value) and info.value.exit_code == 2


def test_the_later_option_wins_per_key():
    out = parse_object_options(["vase:reflection=0.2:ior=1.5", "vase:reflection=0.4", "water:shape=ground"])
    assert out == {"vase": ObjectSettings(reflection=0.4, ior=1.5), "water": ObjectSettings(shape=Shape.GROUND)}


def test_properties_use_the_prefix_and_ignore_other_properties():
    s = settings_from_properties({"bary_reflection": 0.5, "bary_colour": [1, 0.5, 0.25], "cycles": 3}, "vase")
    assert s == ObjectSettings(reflection=0.5, colour=(1.0, 0.5, 0.25))
    with pytest.raises(UsageError, match="vase: unknown key 'shine'"):
        settings_from_properties({"bary_shine": 1}, "vase")


def test_an_unknown_name_lists_the_names_that_exist():
    check_names({"vase": ObjectSettings()}, ["vase", "floor"], "--object")
    with pytest.raises(UsageError, match="no object named 'cup'; the objects are 'floor', 'vase'"):
        check_names({"cup": ObjectSettings()}, ["vase", "floor"], "--object")


settings = st.builds(
    ObjectSettings,
    reflection=st.none() | st.floats(0, 1),
    transmission=st.none() | st.floats(0, 1),
    ior=st.none() | st.floats(0.01, 4),
    fresnel=st.none() | st.booleans(),
    colour=st.none() | st.tuples(*[st.floats(0, 10)] * 3),
    shape=st.none() | st.sampled_from(Shape),
    relief_px=st.none() | st.floats(0.5, 500),
    round=st.none() | st.floats(0, 1),
    motion=st.none() | st.sampled_from(Motion),
    amplitude_px=st.none() | st.floats(0, 50),
    period_frames=st.none() | st.floats(1, 500),
)


@given(settings)
def test_properties_round_trip(s):
    assert settings_from_properties(s.properties(), "x") == s


@given(settings, settings)
def test_merge_takes_every_key_the_second_sets(a, b):
    m = a.merged(b)
    for key, value in b.items().items():
        assert m.items()[key] == value
    for key, value in a.items().items():
        if key not in b.items():
            assert m.items()[key] == value


def _word(value) -> str:
    if isinstance(value, list):
        return ",".join(repr(v) for v in value)
    return repr(value) if isinstance(value, float) else str(value)


@given(settings)
def test_the_option_text_round_trips(s):
    words = [f"{k}={_word(v)}" for k, v in s.items().items()]
    if not words:
        return
    name, back = parse_object_option("obj:" + ":".join(words))
    assert name == "obj" and back == s
    assert all(math.isfinite(v) for v in back.items().values() if isinstance(v, float))


def test_a_recipe_table_takes_numbers_and_lists():
    assert settings_of({"ior": 1, "colour": [0.1, 0.2, 0.3]}, "shot.toml [objects.glass]") == ObjectSettings(
        ior=1.0, colour=(0.1, 0.2, 0.3)
    )
