"""The PNG writer: files OpenImageIO (libpng) reads back exactly, with their metadata."""

import numpy as np
import pytest

from bary_comp.io.png import encode_png, sub_filtered
from tests.imagefiles import read_file


@pytest.mark.parametrize("channels", [1, 2, 3, 4])
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
@pytest.mark.parametrize("level", [0, 1, 3, 6])
def test_round_trip_through_libpng(tmp_path, channels, dtype, level):
    top = np.iinfo(dtype).max
    pixels = np.random.default_rng(channels).integers(0, top + 1, size=(7, 9, channels)).astype(dtype)
    path = tmp_path / "a.png"
    path.write_bytes(
        encode_png(pixels, level=level, text=(("Software", "bary-comp"), ("bary-comp:T0", "ü/x.####.png")))
    )
    import OpenImageIO as oiio

    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(str(path), config)
    got = inp.read_image(oiio.UINT8 if dtype == np.uint8 else oiio.UINT16)
    spec = inp.spec()
    inp.close()
    np.testing.assert_array_equal(got.reshape(pixels.shape), pixels)
    assert spec.getattribute("Software") == "bary-comp"
    assert spec.getattribute("bary-comp:T0") == "ü/x.####.png"


def test_sub_filter_is_the_left_difference():
    pixels = np.array([[[10, 20, 30], [15, 10, 40]]], np.uint8)
    rows = sub_filtered(pixels)
    assert rows.tolist() == [[1, 10, 20, 30, 5, (10 - 20) % 256, 10]]


def test_rejects_what_png_cannot_hold():
    with pytest.raises(ValueError):
        encode_png(np.zeros((2, 2, 3), np.float32))
    with pytest.raises(ValueError):
        encode_png(np.zeros((2, 2, 5), np.uint8))


def test_srgb_chunk_only_when_asked():
    pixels = np.zeros((1, 1, 3), np.uint8)
    assert b"sRGB" in encode_png(pixels, srgb=True) and b"sRGB" not in encode_png(pixels, srgb=False)


def test_cli_png_is_read_back_by_libpng(seqs):
    from typer.testing import CliRunner

    from bary_comp.cli.app import render_app

    root, _ = seqs
    r = CliRunner().invoke(
        render_app, [str(root / "T0"), str(root / "T1"), str(root / "W"), "-o", str(root / "o" / "c.####.png")]
    )
    assert r.exit_code == 0, r.output
    assert read_file(root / "o" / "c.1001.png").shape == (12, 16, 3)
