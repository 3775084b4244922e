"""Attributes an image file is written with, read back with OpenImageIO (mutants of
bary_comp/io/write.py that survived the rest of the suite: docs/testing.md)."""

import numpy as np
import pytest

from bary_comp.io.write import FileFormat, write_image


def _spec(path):
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    assert inp is not None, oiio.geterror()
    spec = inp.spec()
    pixels = inp.read_image(oiio.FLOAT)
    inp.close()
    return spec, pixels


def test_metadata_of_every_kind_and_format_attributes_reach_the_file(tmp_path):
    pixels = np.random.default_rng(1).random((3, 4, 4)).astype(np.float32)
    metadata = (
        ("bary:flag", True),
        ("bary:count", 7),
        ("bary:gain", 0.5),
        ("bary:note", "lily"),
        ("FramesPerSecond", (24000, 1001)),
        ("bary:vector", (0.25, 0.5, 0.75)),
    )
    path = tmp_path / "m.exr"
    write_image(str(path), pixels, FileFormat("float", (("compression", "piz"),)), ("R", "G", "B", "A"), metadata)
    spec, got = _spec(path)
    np.testing.assert_array_equal(got, pixels)
    assert spec.getattribute("compression") == "piz"
    assert spec.getattribute("bary:flag") == 1
    assert spec.getattribute("bary:count") == 7
    assert spec.getattribute("bary:gain") == pytest.approx(0.5)
    assert spec.getattribute("bary:note") == "lily"
    assert tuple(spec.getattribute("FramesPerSecond")) == (24000, 1001)
    assert tuple(spec.getattribute("bary:vector")) == pytest.approx((0.25, 0.5, 0.75))
    assert spec.alpha_channel == 3


def test_three_channels_have_no_alpha(tmp_path):
    pixels = np.random.default_rng(2).random((3, 4, 3)).astype(np.float32)
    path = tmp_path / "rgb.exr"
    write_image(str(path), pixels, FileFormat("float"), ("R", "G", "B"))
    spec, got = _spec(path)
    assert spec.alpha_channel == -1 and spec.nchannels == 3
    np.testing.assert_array_equal(got, pixels)


def test_other_tuples_are_not_written(tmp_path):
    path = tmp_path / "t.exr"
    write_image(
        str(path), np.zeros((2, 2, 3), np.float32), FileFormat("float"), ("R", "G", "B"), (("bary:ints", (1, 2, 3)),)
    )
    spec, _ = _spec(path)
    assert spec.getattribute("bary:ints") is None


def test_rgba_tiff_from_a_render_marks_its_alpha(tmp_path):
    from typer.testing import CliRunner

    from bary_comp.cli.app import render_app
    from tests.imagefiles import write_sequence

    rng = np.random.default_rng(4)
    for label in ("T0", "T1", "W"):
        write_sequence(
            tmp_path / label,
            label.lower(),
            {1: rng.random((3, 4, 4), dtype=np.float32)},
            ext="exr",
            channels=["R", "G", "B", "A"],
        )
    result = CliRunner().invoke(
        render_app, [str(tmp_path / k) for k in ("T0", "T1", "W")] + ["-o", str(tmp_path / "o.####.tif"), "-q"]
    )
    assert result.exit_code == 0, result.output
    spec, _ = _spec(tmp_path / "o.0001.tif")
    assert spec.nchannels == 4 and spec.alpha_channel == 3


def test_origin_sets_the_data_and_display_windows(tmp_path):
    pixels = np.random.default_rng(3).random((3, 5, 3)).astype(np.float32)
    path = tmp_path / "o.exr"
    write_image(str(path), pixels, FileFormat("float"), ("R", "G", "B"), origin=(7, -2))
    spec, got = _spec(path)
    assert (spec.x, spec.y, spec.width, spec.height) == (7, -2, 5, 3)
    assert (spec.full_x, spec.full_y, spec.full_width, spec.full_height) == (7, -2, 5, 3)
    np.testing.assert_array_equal(got, pixels)
