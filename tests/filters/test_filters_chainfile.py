"""TOML chain files: round trip, atomic save, errors that name the file, no evaluation."""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings

from bary_comp import filters as F
from bary_comp.filters import Blur, Chain, FilterError, Hue, Ramp, dumps_chain, load_chain, loads_chain, save_chain
from tests.filters.strategies import chains


def test_format_and_round_trip(tmp_path):
    c = Chain([Hue(30.0), Blur(2.5, kind="guided", guide="t0"), Ramp((0.0, 0.5, 1.0), (0.0, 0.8, 1.0))])
    text = dumps_chain(c)
    assert text.startswith("version = 1\n")
    assert '[[filter]]\nname = "hue"\nshift_deg = 30.0\nspace = "oklch"\n' in text
    assert "stops = [0.0, 0.5, 1.0]" in text
    p = tmp_path / "look.toml"
    save_chain(c, p)
    assert load_chain(p) == c
    assert p.read_text() == text
    assert [f.name for f in tmp_path.iterdir()] == ["look.toml"]  # no temp file left


@given(chains)
@settings(max_examples=60, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
def test_round_trip_property(chain):
    assert loads_chain(dumps_chain(chain)) == chain


def test_save_replaces_atomically_and_keeps_mode(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("old")
    os.chmod(p, 0o640)
    save_chain(Chain([Hue(1.0)]), p)
    assert load_chain(p) == Chain([Hue(1.0)])
    assert (p.stat().st_mode & 0o777) == 0o640


def test_presets_and_version_optional():
    c = loads_chain('[[filter]]\nname = "soft"\n[[filter]]\nname = "hue"\nshift_deg = 10\n')
    assert c == F.preset("soft") + [Hue(10.0)]
    assert loads_chain("") == Chain()


@pytest.mark.parametrize(
    "text,match",
    [
        ('[[filter]]\nname = "nope"\n', "unknown filter 'nope'"),
        (
            '[[filter]]\nname = "hue"\nshift = 3.0\n',
            r"filter #1 \(hue\): unknown option 'shift'; options: shift_deg, space",
        ),
        ('[[filter]]\nname = "hue"\nshift_deg = "30"\n', "shift_deg='30' is invalid .got str"),
        ('[[filter]]\nname = "dither"\nlevels = 2.0\n', "levels=2.0 is invalid .got float"),
        ('[[filter]]\nname = "hue"\nshift_deg = true\n', "got bool"),
        ('[[filter]]\nname = "hue"\nshift_deg = nan\n', "not finite"),
        ('[[filter]]\nname = "hue"\nshift_deg = inf\n', "not finite"),
        ('[[filter]]\nname = "blur"\nsigma_px = 1e9\n', "out of range"),
        ('[[filter]]\nname = "hue"\nshift_deg = 1979-05-27\n', "got date"),
        ('[[filter]]\nname = "hue"\nshift_deg = {x = 1}\n', "got dict"),
        ('[[filter]]\nname = "ramp"\nstops = [0.0, "a"]\n', "stops="),
        ("[[filter]]\nshift_deg = 1.0\n", "needs name"),
        ('[[filter]]\nname = "soft"\nsigma_px = 1.0\n', "presets take no options"),
        ("version = 2\n", "version = 2 is not supported"),
        ("version = true\n", "version = True"),
        ("filters = []\n", "unknown top-level key.*'filters'"),
        ("filter = 3\n", "array of tables"),
        ("filter = [1]\n", "must be a table"),
        ("name = \n", "not a valid TOML"),
        ("[[filter]]\nname = \"__import__('os').system('echo hi')\"\n", "unknown filter"),
        ('[[filter]]\nname = "hue"\nshift_deg = "__import__(\'os\')"\n', "got str"),
        ('[[filter]]\nname = "blur"\nkind = "__import__(\'os\')"\n', "one of gaussian"),
        ('[[filter]]\nname = "hue"\n"__class__" = 1\n', "unknown option '__class__'"),
    ],
)
def test_errors_name_the_file(tmp_path, text, match):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(FilterError, match=match) as info:
        load_chain(p)
    assert str(p) in str(info.value)


def test_unreadable_files(tmp_path):
    with pytest.raises(FilterError, match="missing.toml: cannot read"):
        load_chain(tmp_path / "missing.toml")
    p = tmp_path / "bin.toml"
    p.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(FilterError, match="bin.toml: chain file is not UTF-8"):
        load_chain(p)
