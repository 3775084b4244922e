"""Integer codes to values on every route a render takes, at 8 and 16 bits.

An integer input is decoded either through lookup tables (no conversion, or sRGB to linear
Rec.709) or, when the conversion to the working space is not a table (``--working-space``), by
normalising ``code / (2**bits - 1)`` and converting with OCIO. Both routes, for colour and for
alpha, are checked against numpy on the codes in the files (and OCIO called directly), with the
extreme codes 0, 1, top - 1 and top in every file, where a wrong divisor shows most.
"""

import numpy as np
import pytest

from bary_comp.colour.config import SRGB
from tests.imagefiles import write_file
from tests.values_refs import blend, ocio_convert, read_back, render, srgb_decode, write_png

SIZE = (9, 13)
RAW = ["--t0-colorspace", "Raw", "--t1-colorspace", "Raw", "--w-colorspace", "Raw"]


def _codes(seed, bits, channels):
    top = 2**bits - 1
    rng = np.random.default_rng(seed)
    samples = rng.integers(0, top + 1, size=(*SIZE, channels))
    samples[0, :4] = np.array([0, 1, top - 1, top])[:, None]  # the ends of the range in every channel
    if channels == 4:
        samples[..., 3] = np.clip(samples[..., 3], 1, top - 1)  # alpha neither 0 nor 1, so colour matters
        samples[1, :2, 3] = (1, top - 1)
    return samples.astype(np.uint8 if bits == 8 else np.uint16)


def _decode(samples, route):
    """Colour values in the working space from the codes, as the route should give them."""
    top = float(np.iinfo(samples.dtype).max)
    values = samples[..., :3].astype(np.float64) / top
    if route == "table-srgb":
        return srgb_decode(values)
    if route == "table-raw":
        return values
    return ocio_convert(values, SRGB, "ACEScg")


ROUTES = {"table-srgb": [], "table-raw": RAW, "general": ["--working-space", "ACEScg"]}


@pytest.mark.parametrize("route", list(ROUTES))
@pytest.mark.parametrize("bits", [8, 16])
def test_codes_to_values(tmp_path, route, bits):
    t0, t1, w = _codes(1, bits, 4), _codes(2, bits, 4), _codes(3, bits, 3)
    for name, samples in (("t0", t0), ("t1", t1), ("w", w)):
        write_png(tmp_path / f"{name}.png", samples, color_type=6 if samples.shape[2] == 4 else 2)
    render(
        tmp_path / "t0.png",
        tmp_path / "t1.png",
        tmp_path / "w.png",
        "-o",
        tmp_path / "c.exr",
        "--exr-type",
        "float",
        *ROUTES[route],
    )
    got = read_back(tmp_path / "c.exr")
    top = 2**bits - 1
    weights = np.clip(_decode(w, route), 0, 1)
    colour = blend(_decode(t0, route), _decode(t1, route), weights)
    alpha = blend(t0[..., 3:] / top, t1[..., 3:] / top, weights.mean(axis=2, keepdims=True))
    np.testing.assert_allclose(got[..., :3], colour, rtol=0, atol=2e-6)
    np.testing.assert_allclose(got[..., 3:], alpha, rtol=0, atol=2e-6)


@pytest.mark.parametrize("route", ["table-raw", "general"])
def test_16_bit_tiff_codes(tmp_path, route):
    """16-bit TIFF (read by OpenImageIO, not the PNG decoder) on both routes."""
    samples = {name: _codes(seed, 16, 3) for seed, name in enumerate(("t0", "t1", "w"))}
    for name, s in samples.items():
        write_file(tmp_path / f"{name}.tif", s)
    render(
        tmp_path / "t0.tif",
        tmp_path / "t1.tif",
        tmp_path / "w.tif",
        "-o",
        tmp_path / "c.exr",
        "--exr-type",
        "float",
        *ROUTES[route],
    )
    weights = np.clip(_decode(samples["w"], route), 0, 1)
    colour = blend(_decode(samples["t0"], route), _decode(samples["t1"], route), weights)
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), colour, rtol=0, atol=2e-6)
