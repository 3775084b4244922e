import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bary_comp.errors import InputError, UsageError
from bary_comp.io.sequence import (
    FramePattern,
    format_frames,
    output_pattern,
    parse_frames,
    parse_pattern,
    resolve_source,
)
from tests.imagefiles import write_file

PIX = np.zeros((2, 2, 3), np.uint8)


def touch_frames(folder, name, frames, pad=4, ext="png"):
    folder.mkdir(parents=True, exist_ok=True)
    for f in frames:
        write_file(folder / f"{name}.{f:0{pad}d}.{ext}", PIX)


@pytest.mark.parametrize(
    "text, pad",
    [
        ("a/lily.####.exr", 4),
        ("a/lily.%04d.exr", 4),
        ("a/lily.@@@@.exr", 4),
        ("a/lily.#.exr", 1),
        ("a/lily.%d.exr", 1),
        ("a/lily.$F4.exr", 4),
        ("a/lily.1001-1048####.exr", 4),
    ],
)
def test_notations_give_padding(text, pad):
    p = parse_pattern(text)
    assert p is not None and p.pad == pad
    assert p.head == "a/lily." and p.tail == ".exr"


def test_hash_is_one_digit_each():
    assert parse_pattern("x.##.png").path(5) == "x.05.png"
    assert parse_pattern("x.####.png").path(5) == "x.0005.png"


def test_range_in_pattern_is_declared():
    p = parse_pattern("lily.1001-1003#.exr")
    assert p.declared == (1001, 1002, 1003)


def test_plain_name_is_not_a_pattern():
    assert parse_pattern("lily.exr") is None
    assert parse_pattern("lily.1001.exr") is None


def test_rollover_999_to_1000(tmp_path):
    touch_frames(tmp_path / "s", "x", range(995, 1005), pad=3)
    src = resolve_source("T0", str(tmp_path / "s"))
    assert src.frames == tuple(range(995, 1005))
    assert str(src.pattern).endswith("x.###.png")


def test_frames_past_padding_belong(tmp_path):
    touch_frames(tmp_path / "s", "x", [9998, 9999, 10000, 10001])
    src = resolve_source("T0", str(tmp_path / "s" / "x.####.png"))
    assert src.frames == (9998, 9999, 10000, 10001)
    assert src.path(10000).endswith("x.10000.png")


def test_other_padding_does_not_belong(tmp_path):
    touch_frames(tmp_path / "s", "x", [1, 2, 3], pad=4)
    touch_frames(tmp_path / "s", "x", [4], pad=5)
    src = resolve_source("T0", str(tmp_path / "s" / "x.####.png"))
    assert src.frames == (1, 2, 3)


def test_printf_and_hash_patterns_find_the_same(tmp_path):
    touch_frames(tmp_path / "s", "x", range(1, 6))
    a = resolve_source("T0", str(tmp_path / "s" / "x.####.png"))
    b = resolve_source("T0", str(tmp_path / "s" / "x.%04d.png"))
    c = resolve_source("T0", str(tmp_path / "s" / "x.@@@@.png"))
    assert a.frames == b.frames == c.frames == (1, 2, 3, 4, 5)


def test_gaps_are_kept(tmp_path):
    touch_frames(tmp_path / "s", "x", [1, 2, 4, 7])
    assert resolve_source("T0", str(tmp_path / "s")).frames == (1, 2, 4, 7)


def test_directory_with_one_still(tmp_path):
    (tmp_path / "s").mkdir()
    write_file(tmp_path / "s" / "painting.png", PIX)
    src = resolve_source("T0", str(tmp_path / "s"))
    assert src.is_still and src.path(42).endswith("painting.png")


def test_file_is_a_still(tmp_path):
    path = write_file(tmp_path / "painting.png", PIX)
    src = resolve_source("T1", str(path))
    assert src.is_still


def test_empty_directory_is_an_error(tmp_path):
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "notes.txt").write_text("x")
    with pytest.raises(InputError, match="no image sequence.*notes.txt"):
        resolve_source("W", str(tmp_path / "s"))


def test_directory_with_several_sequences_lists_them(tmp_path):
    touch_frames(tmp_path / "s", "a", [1, 2])
    touch_frames(tmp_path / "s", "b", [5, 6])
    with pytest.raises(InputError) as info:
        resolve_source("W", str(tmp_path / "s"))
    assert "a.####.png" in str(info.value) and "b.####.png" in str(info.value)
    assert "W" in str(info.value)


def test_unpadded_number_beside_a_padded_sequence_is_reported(tmp_path):
    """x.0.png is not frame 0 of x.####.png (that is x.0000.png): a second sequence, not a file
    left out without a word."""
    touch_frames(tmp_path / "s", "x", [1, 2])
    (tmp_path / "s" / "x.0.png").write_bytes(b"")
    with pytest.raises(InputError) as info:
        resolve_source("T0", str(tmp_path / "s"))
    assert "x.####.png (1-2)" in str(info.value) and "x.#.png (0)" in str(info.value)


def test_pattern_matching_nothing(tmp_path):
    with pytest.raises(InputError, match="no files match"):
        resolve_source("T0", str(tmp_path / "nothing.####.exr"))


def test_missing_path(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        resolve_source("T0", str(tmp_path / "nothing.exr"))


def test_names_with_spaces_and_unicode(tmp_path):
    folder = tmp_path / "my shot $(x) ü"
    touch_frames(folder, "lily pond", [1, 2])
    assert resolve_source("T0", str(folder)).frames == (1, 2)
    assert resolve_source("T0", str(folder / "lily pond.####.png")).frames == (1, 2)


@pytest.mark.parametrize(
    "text, frames", [("1001-1004", (1001, 1002, 1003, 1004)), ("1-9x4", (1, 5, 9)), ("1,5,9", (1, 5, 9)), ("3", (3,))]
)
def test_parse_frames(text, frames):
    assert parse_frames(text) == frames


@pytest.mark.parametrize("text", ["abc", "1-10x0", "", "1-100000000000"])
def test_parse_frames_errors_are_usage_errors(text):
    with pytest.raises(UsageError, match="--frames"):
        parse_frames(text)


@given(st.lists(st.integers(-50, 5000), min_size=1, max_size=40))
@settings(max_examples=60, deadline=None)
def test_frame_sets_round_trip(frames):
    assert parse_frames(format_frames(frames)) == tuple(sorted(set(frames)))


@given(st.text(max_size=30))
@settings(max_examples=200, deadline=None)
def test_frame_parser_parses_or_raises_usage_error(text):
    try:
        frames = parse_frames(text)
    except UsageError:
        return
    assert parse_frames(format_frames(frames)) == frames


@given(st.text(alphabet="ab._-#@%0123456789d/", max_size=20))
@settings(max_examples=200, deadline=None)
def test_pattern_parser_never_raises(text):
    p = parse_pattern(text)
    if p is not None:
        again = parse_pattern(str(p))
        assert again is not None and (again.head, again.pad, again.tail) == (p.head, p.pad, p.tail)


def test_output_needs_a_frame_token_for_many_frames():
    with pytest.raises(UsageError, match="no frame token"):
        output_pattern("out.exr", (1, 2))
    assert output_pattern("out.exr", (1,)) is None
    assert isinstance(output_pattern("out.####.exr", (1, 2)), FramePattern)
