"""Attributes an image file is written with, read back with OpenImageIO (mutants of
compositor/images/write.py that survived the rest of the suite: docs/testing.md)."""

import numpy as np
import pytest

from compositor.images.write import FileFormat, write_image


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
    metadata = (("bary:flag", True), ("bary:count", 7), ("bary:gain", 0.5), ("bary:note", "lily"),
                ("FramesPerSecond", (24000, 1001)), ("bary:vector", (0.25, 0.5, 0.75)))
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
