"""Half <-> float conversions: bit for bit what numpy's IEEE casts give, NaN/Inf included."""

import warnings

import numpy as np
import pytest

from bary_comp.io.channels import select_channels
from bary_comp.io.dtype import to_float32, to_half
from bary_comp.io.probe import read_props
from bary_comp.io.read import read_pixels
from tests.imagefiles import write_file


def _numpy_cast(x, dtype):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # overflow to infinity is the point
        return x.astype(dtype)


@pytest.mark.cpu_levels
def test_every_half_converts_to_the_same_float():
    halves = np.arange(65536, dtype=np.uint16).view(np.float16).reshape(256, 64, 4)
    got = to_float32(halves)
    want = halves.astype(np.float32)
    assert got.dtype == np.float32 and got.shape == halves.shape
    nan = np.isnan(want)
    np.testing.assert_array_equal(np.isnan(got), nan)
    np.testing.assert_array_equal(got.view(np.uint32)[~nan], want.view(np.uint32)[~nan])


@pytest.mark.cpu_levels
@pytest.mark.parametrize("shape", [(7, 5, 3), (1, 9, 4), (300, 2, 1)])
def test_floats_round_to_the_same_halves(shape):
    rng = np.random.default_rng(len(shape))
    edges = np.array(
        [
            0.0,
            -0.0,
            65504,
            65519,
            65520,
            1e9,
            -1e9,
            np.inf,
            -np.inf,
            np.nan,
            5.96e-8,
            2.98e-8,
            2.99e-8,
            2049,
            2051,
            1 / 3,
        ],
        np.float32,
    )
    x = (rng.standard_normal(shape) * 3000).astype(np.float32)
    x.reshape(-1)[: min(x.size, edges.size)] = edges[: x.size]
    got = to_half(x)
    want = _numpy_cast(x, np.float16)
    assert got.dtype == np.float16 and got.shape == shape
    np.testing.assert_array_equal(got.view(np.uint16), want.view(np.uint16))


def test_to_half_takes_float32_only():
    with pytest.raises(TypeError):
        to_half(np.zeros((2, 2, 3), np.float64))


def test_half_files_read_as_float32_equal_to_the_readers_own_conversion(tmp_path):
    import OpenImageIO as oiio

    pixels = np.random.default_rng(2).standard_normal((9, 11, 4)).astype(np.float32) * 100
    pixels[0, 0] = [np.nan, np.inf, -np.inf, 70000]
    path = write_file(tmp_path / "h.exr", pixels, pixel_type="half")
    props = read_props(str(path))
    got = read_pixels(str(path), select_channels(props, None, label="T1"), props.parts[0])
    inp = oiio.ImageInput.open(str(path))
    want = inp.read_image(oiio.FLOAT)
    inp.close()
    assert got.dtype == np.float32
    np.testing.assert_array_equal(got, want[:, :, : got.shape[2]])
