"""TIFF, JPEG, DPX, HDR and 16-bit PNG, read and written, compared by value.

Reading: T0 and T1 in the format, W a float EXR, the output a float EXR; expected from the values
OpenImageIO decodes from the input files (sRGB-decoded for the integer formats, as stored for
float TIFF and HDR). Writing: float EXR inputs, the output in the format, read back with
OpenImageIO; expected from numpy: the nearest code of the sRGB-encoded composite for integer
outputs (at the output's own bit depth), the linear composite for float ones.
"""

import numpy as np
import pytest

from tests.imagefiles import write_file
from tests.values_refs import blend, codes, read_back, read_codes, render, smooth, spec_of, srgb_decode, srgb_encode

SIZE = (24, 32)

# name -> (extension, stored type, write attributes, linear by convention)
INPUTS = {
    "tiff-8": ("tif", np.uint8, [], False),
    "tiff-16": ("tif", np.uint16, [], False),
    "tiff-float": ("tif", np.float32, [], True),
    "jpeg": ("jpg", np.uint8, [("Compression", "jpeg:90")], False),
    "dpx-8": ("dpx", np.uint8, [], False),
    "dpx-10": ("dpx", np.uint16, [("oiio:BitsPerSample", 10)], False),
    "dpx-12": ("dpx", np.uint16, [("oiio:BitsPerSample", 12)], False),
    "dpx-16": ("dpx", np.uint16, [], False),
    "hdr": ("hdr", np.float32, [], True),
}


def _weights(path):
    w = np.stack(
        [
            smooth((*SIZE, 1), 40)[..., 0],
            1 - smooth((*SIZE, 1), 41)[..., 0],
            np.linspace(0.05, 0.95, SIZE[1])[None, :].repeat(SIZE[0], 0),
        ],
        axis=2,
    ).astype(np.float32)
    write_file(path, w, pixel_type="float")
    return w.astype(np.float64)


@pytest.mark.parametrize("kind", list(INPUTS))
def test_input_format_values(tmp_path, kind):
    ext, dtype, attrs, linear = INPUTS[kind]
    stored = {}
    for seed, name in ((10, "t0"), (11, "t1")):
        values = smooth((*SIZE, 3), seed, high=2.5 if linear else 0.95)
        pixels = values.astype(np.float32) if linear else np.rint(values * np.iinfo(dtype).max).astype(dtype)
        path = write_file(tmp_path / f"{name}.{ext}", pixels, attrs=attrs)
        decoded = read_back(path)  # what the file holds, as OpenImageIO decodes it
        stored[name] = decoded if linear else srgb_decode(decoded)
    w = _weights(tmp_path / "w.exr")
    render(
        tmp_path / f"t0.{ext}",
        tmp_path / f"t1.{ext}",
        tmp_path / "w.exr",
        "-o",
        tmp_path / "c.exr",
        "--exr-type",
        "float",
    )
    expected = blend(stored["t0"], stored["t1"], w)
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), expected, rtol=0, atol=2e-6 * max(1, expected.max()))


def _float_inputs(root, *, extremes=True, noise=0.02):
    t0 = smooth((*SIZE, 3), 20, low=0.0, high=1.0, noise=noise).astype(np.float32)
    t1 = smooth((*SIZE, 3), 21, low=0.0, high=1.0, noise=noise).astype(np.float32)
    if extremes:  # black, the sRGB toe, white and above white (clipped by integer outputs)
        t0[0, :4] = np.array([0.0, 1e-4, 1.0, 2.5], np.float32)[:, None]
        t1[0, 3] = 2.5
    for name, v in (("t0", t0), ("t1", t1)):
        write_file(root / f"{name}.exr", v, pixel_type="float")
    w = _weights(root / "w.exr")
    return blend(t0, t1, w)


# name -> (output name, extra options, bits of the codes stored, OIIO type the file must have)
INTEGER_OUTPUTS = {
    "png-8": ("c.png", [], 8, "uint8"),
    "png-16": ("c.png", ["--bit-depth", "16"], 16, "uint16"),
    "tiff-8": ("c.tif", [], 8, "uint8"),
    "tiff-16": ("c.tif", ["--bit-depth", "16"], 16, "uint16"),
    "dpx-8": ("c.dpx", ["--bit-depth", "8"], 8, "uint8"),
    "dpx-10": ("c.dpx", [], 10, "uint16"),
    "dpx-12": ("c.dpx", ["--bit-depth", "12"], 12, "uint16"),
    "dpx-16": ("c.dpx", ["--bit-depth", "16"], 16, "uint16"),
}


@pytest.mark.parametrize("kind", list(INTEGER_OUTPUTS))
def test_integer_output_values(tmp_path, kind):
    """Each value is the nearest code of its bit depth: at most one code off where float32 and
    float64 land on either side of a half code, and almost everywhere exact."""
    name, options, bits, oiio_type = INTEGER_OUTPUTS[kind]
    composite = _float_inputs(tmp_path)
    render(tmp_path / "t0.exr", tmp_path / "t1.exr", tmp_path / "w.exr", "-o", tmp_path / name, *options)
    spec = spec_of(tmp_path / name)
    assert str(spec.format) == oiio_type
    if name.endswith(".dpx"):
        assert spec.get_int_attribute("oiio:BitsPerSample") == bits
    # OIIO hands 10- and 12-bit DPX codes over scaled to 16 bits (the code's bits repeated below it).
    got = read_codes(tmp_path / name).astype(np.int64) >> (16 - bits if bits in (10, 12) else 0)
    expected = codes(srgb_encode(composite), bits)
    assert np.abs(got - expected).max() <= 1
    assert np.mean(got == expected) > 0.99


@pytest.mark.parametrize(
    "name, options, bound",
    [
        ("c.tif", ["--bit-depth", "32"], 2e-6),  # float32 stored as computed
        ("c.hdr", [], 2.0**-7),  # RGBE: the largest channel's 8-bit mantissa, truncated (up to 2**-7 of it)
    ],
)
def test_float_output_values(tmp_path, name, options, bound):
    """Float outputs hold the linear composite; the bound is relative to each pixel's largest channel."""
    composite = _float_inputs(tmp_path)
    render(tmp_path / "t0.exr", tmp_path / "t1.exr", tmp_path / "w.exr", "-o", tmp_path / name, *options)
    got = read_back(tmp_path / name)
    scale = np.maximum(composite.max(axis=2, keepdims=True), 1e-3)
    assert (np.abs(got - composite) / scale).max() <= bound


# Measured: quality 95, 12 codes at most and 1.82 on average; quality 100, 12 and 1.45 (the
# largest errors are 4:2:0 chroma at the corners).
@pytest.mark.parametrize("quality, max_codes, mean_codes", [(95, 14, 2.0), (100, 14, 1.6)])
def test_jpeg_output_values(tmp_path, quality, max_codes, mean_codes):
    """JPEG is lossy: the stated bounds (in 8-bit codes, measured on this smooth picture) hold
    for the decoded file against the exact sRGB codes of the composite."""
    # Without single-pixel edges or noise, which JPEG's 4:2:0 chroma (OIIO's default) cannot hold.
    composite = _float_inputs(tmp_path, extremes=False, noise=0.0)
    render(
        tmp_path / "t0.exr",
        tmp_path / "t1.exr",
        tmp_path / "w.exr",
        "-o",
        tmp_path / "c.jpg",
        "--jpeg-quality",
        quality,
    )
    error = np.abs(read_back(tmp_path / "c.jpg") * 255 - codes(srgb_encode(composite), 8))
    assert error.max() <= max_codes and error.mean() <= mean_codes, (error.max(), error.mean())
