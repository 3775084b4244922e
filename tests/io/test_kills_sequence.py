"""Frame numbers, paths and directory grouping, against names written here (mutants of
bary_comp/io/sequence.py that survived the rest of the suite: docs/testing.md)."""

import os

import pytest

from bary_comp.errors import InputError
from bary_comp.io.sequence import FramePattern, resolve_source


def _touch(folder, *names):
    folder.mkdir(parents=True, exist_ok=True)
    for name in names:
        (folder / name).write_bytes(b"")


@pytest.mark.parametrize(
    "frame, name", [(0, "x.0000.exr"), (7, "x.0007.exr"), (-12, "x.-0012.exr"), (12345, "x.12345.exr")]
)
def test_paths_of_frames(frame, name):
    assert FramePattern("x.", 4, ".exr").path(frame) == name


@pytest.mark.parametrize(
    "digits, belongs",
    [("1001", True), ("-0012", True), ("10000", True), ("00001", False), ("101", False), ("0101", True)],
)
def test_which_digits_belong_to_a_four_digit_sequence(digits, belongs):
    assert FramePattern("x.", 4, ".exr").matches_digits(digits) is belongs


def test_scan_finds_the_frames_of_its_padding_in_the_current_directory(tmp_path, monkeypatch):
    _touch(tmp_path, "x.1001.exr", "x.1002.exr", "x.10000.exr", "x.01003.exr", "y.1004.exr", "x.1005.exr.tmp")
    monkeypatch.chdir(tmp_path)
    assert FramePattern("x.", 4, ".exr").scan() == (1001, 1002, 10000)


def test_a_directory_ignores_hidden_files_and_keeps_unpadded_frames(tmp_path):
    _touch(tmp_path / "s", ".x.0001.png", "x.1.png", "x.2.png", "x.10.png")
    src = resolve_source("T0", str(tmp_path / "s"))
    assert src.frames == (1, 2, 10)
    assert src.path(3) == os.path.join(str(tmp_path / "s"), "x.3.png")


def test_a_directory_with_a_sequence_and_a_still_lists_both(tmp_path):
    _touch(tmp_path / "s", "x.0001.png", "x.0002.png", "plate.png")
    with pytest.raises(InputError) as err:
        resolve_source("T0", str(tmp_path / "s"))
    assert "2 image sequences or stills" in str(err.value)
    assert "x.####.png (1-2)" in str(err.value) and "plate.png (still)" in str(err.value)


def test_two_paddings_of_one_name_are_two_sequences(tmp_path):
    _touch(tmp_path / "s", "x.0001.png", "x.0002.png", "x.001.png")
    with pytest.raises(InputError) as err:
        resolve_source("T0", str(tmp_path / "s"))
    assert "x.###.png (1)" in str(err.value) and "x.####.png (1-2)" in str(err.value)
