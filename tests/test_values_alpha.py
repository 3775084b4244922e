"""Alpha in every input kind, through a whole render, against numpy on the values in the files.

T0 and T1 carry alpha strictly between 0 and 1 (straight, not premultiplied), W is a float EXR
whose three channels differ, and the output is a float EXR, so every value can be checked:
colour C = T0 + W (T1 - T0) per channel on the decoded colour, alpha A = A0 + mean(W) (A1 - A0).
Files the fast PNG decoder takes (8/16-bit RGBA, not interlaced) and files OpenImageIO reads
(grey + alpha, palette + tRNS, interlaced, TIFF, EXR) are both covered, on both the banded route
(no W filter) and the whole-frame route (a spatial filter at its identity setting).
"""

import numpy as np
import pytest

from bary_comp.io import png_read
from tests.imagefiles import write_file
from tests.values_refs import codes, read_back, read_codes, render, smooth, srgb_decode, srgb_encode, write_png

SIZE = (19, 23)  # odd sizes, more than one Adam7 block
# Float32 blending of values near 1: a few units in the last place.
ATOL = 2e-6


def _alpha_codes(rng, top, shape):
    """Alpha codes spread over the range but never 0 or the top: neither transparent nor opaque."""
    return rng.integers(max(1, top // 50), top - max(1, top // 50), size=shape)


def _png_rgba(path, rng, bits, interlace):
    top = 2**bits - 1
    dtype = np.uint8 if bits == 8 else np.uint16
    samples = np.concatenate(
        [np.rint(smooth((*SIZE, 3), int(rng.integers(99))) * top), _alpha_codes(rng, top, (*SIZE, 1))], axis=2
    ).astype(dtype)
    write_png(path, samples, color_type=6, interlace=interlace)
    return srgb_decode(samples[..., :3] / top), samples[..., 3:] / top


def _png_grey_alpha(path, rng, bits):
    top = 2**bits - 1
    dtype = np.uint8 if bits == 8 else np.uint16
    samples = np.concatenate(
        [np.rint(smooth((*SIZE, 1), int(rng.integers(99))) * top), _alpha_codes(rng, top, (*SIZE, 1))], axis=2
    ).astype(dtype)
    write_png(path, samples, color_type=4)
    return srgb_decode(samples[..., :1] / top), samples[..., 1:] / top


def _png_palette(path, rng):
    palette = rng.integers(0, 256, size=(37, 3))
    trns = _alpha_codes(rng, 255, 37)
    index = rng.integers(0, 37, size=(*SIZE, 1))
    write_png(path, index, color_type=3, palette=palette, trns=trns)
    return srgb_decode(palette[index[..., 0]] / 255), trns[index] / 255


def _tiff_rgba(path, rng, bits):
    top = 2**bits - 1
    dtype = np.uint8 if bits == 8 else np.uint16
    samples = np.concatenate(
        [np.rint(smooth((*SIZE, 3), int(rng.integers(99))) * top), _alpha_codes(rng, top, (*SIZE, 1))], axis=2
    ).astype(dtype)
    # Written as unassociated alpha (TIFF ExtraSamples = 2): the colour stored is straight.
    write_file(path, samples, channels=["R", "G", "B", "A"], attrs=[("oiio:UnassociatedAlpha", 1)])
    return srgb_decode(samples[..., :3] / top), samples[..., 3:] / top


def _exr_rgba(path, rng, pixel_type):
    values = np.concatenate(
        [smooth((*SIZE, 3), int(rng.integers(99)), high=3.0), rng.uniform(0.02, 0.98, (*SIZE, 1))], axis=2
    ).astype(np.float32)
    if pixel_type == "half":
        values = values.astype(np.float16).astype(np.float32)  # exactly what the file stores
    write_file(path, values, pixel_type=pixel_type, channels=["R", "G", "B", "A"])
    return values[..., :3].astype(np.float64), values[..., 3:].astype(np.float64)


# name -> (file extension, writer, whether the fast PNG decoder takes the file)
KINDS = {
    "png-rgba-8": ("png", lambda p, r: _png_rgba(p, r, 8, False), True),
    "png-rgba-16": ("png", lambda p, r: _png_rgba(p, r, 16, False), True),
    "png-rgba-8-interlaced": ("png", lambda p, r: _png_rgba(p, r, 8, True), False),
    "png-rgba-16-interlaced": ("png", lambda p, r: _png_rgba(p, r, 16, True), False),
    "png-grey-alpha-8": ("png", lambda p, r: _png_grey_alpha(p, r, 8), False),
    "png-grey-alpha-16": ("png", lambda p, r: _png_grey_alpha(p, r, 16), False),
    "png-palette-trns-8": ("png", _png_palette, False),
    "tiff-rgba-8": ("tif", lambda p, r: _tiff_rgba(p, r, 8), False),
    "tiff-rgba-16": ("tif", lambda p, r: _tiff_rgba(p, r, 16), False),
    "exr-rgba-half": ("exr", lambda p, r: _exr_rgba(p, r, "half"), False),
    "exr-rgba-float": ("exr", lambda p, r: _exr_rgba(p, r, "float"), False),
}


def _weights(path, seed):
    """A float EXR W whose three channels differ everywhere (one channel's mean is not another's)."""
    w = np.stack(
        [
            smooth((*SIZE, 1), seed)[..., 0],
            1 - smooth((*SIZE, 1), seed + 1)[..., 0],
            np.linspace(0.1, 0.9, SIZE[1])[None, :].repeat(SIZE[0], 0),
        ],
        axis=2,
    ).astype(np.float32)
    assert min(np.abs(w[..., a] - w[..., b]).mean() for a, b in ((0, 1), (1, 2), (0, 2))) > 0.1
    write_file(path, w, pixel_type="float")
    return w.astype(np.float64)


def _expected(t0, t1, w):
    (c0, a0), (c1, a1) = t0, t1
    colour = c0 + w * (c1 - c0)  # grey colour broadcasts over W's three channels
    alpha = a0 + w.mean(axis=2, keepdims=True) * (a1 - a0)
    return colour, alpha


@pytest.mark.parametrize("route", ["banded", "whole-frame"])
@pytest.mark.parametrize("kind", list(KINDS))
def test_alpha_of_every_input_kind(tmp_path, kind, route):
    ext, make, fast = KINDS[kind]
    rng = np.random.default_rng(len(kind))
    t0 = make(tmp_path / f"t0.{ext}", rng)
    t1 = make(tmp_path / f"t1.{ext}", rng)
    assert t0[1].min() > 0 and t0[1].max() < 1 and t1[1].min() > 0 and t1[1].max() < 1
    if ext == "png":  # the route the reader takes is the one this case is about
        assert (png_read.decode((tmp_path / "t0.png").read_bytes()) is not None) == fast
    w = _weights(tmp_path / "w.exr", 5)
    filters = ["-w", "blur=sigma_px=0"] if route == "whole-frame" else []
    render(
        tmp_path / f"t0.{ext}",
        tmp_path / f"t1.{ext}",
        tmp_path / "w.exr",
        "-o",
        tmp_path / "c.exr",
        "--exr-type",
        "float",
        *filters,
    )
    got = read_back(tmp_path / "c.exr")
    colour, alpha = _expected(t0, t1, w)
    assert got.shape == (*SIZE, 4)
    np.testing.assert_allclose(got[..., :3], colour, rtol=0, atol=ATOL * max(1.0, colour.max()))
    np.testing.assert_allclose(got[..., 3:], alpha, rtol=0, atol=ATOL)


def test_alpha_rule_uses_the_mean_of_a_coloured_w(tmp_path):
    """A W with very different channels (pure red, green, blue areas): the alpha weight is their
    mean, not one channel, not the luminance, not the maximum."""
    rng = np.random.default_rng(3)
    t0 = _exr_rgba(tmp_path / "t0.exr", rng, "float")
    t1 = _exr_rgba(tmp_path / "t1.exr", rng, "float")
    w = np.zeros((*SIZE, 3), np.float32)
    w[:, :8, 0] = 0.9
    w[:, 8:16, 1] = 0.6
    w[:, 16:, 2] = 0.3
    w[::2] += np.float32(0.05)
    write_file(tmp_path / "w.exr", w, pixel_type="float")
    render(
        tmp_path / "t0.exr", tmp_path / "t1.exr", tmp_path / "w.exr", "-o", tmp_path / "c.exr", "--exr-type", "float"
    )
    got = read_back(tmp_path / "c.exr")
    colour, alpha = _expected(t0, t1, w.astype(np.float64))
    np.testing.assert_allclose(got[..., :3], colour, rtol=0, atol=1e-5)
    np.testing.assert_allclose(got[..., 3:], alpha, rtol=0, atol=ATOL)
    luminance = w.astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722])
    other = t0[1] + luminance[..., None] * (t1[1] - t0[1])
    assert np.abs(other - alpha).max() > 0.05  # the test tells the mean from other rules


def test_input_without_alpha_counts_as_opaque(tmp_path):
    """T0 without alpha beside T1 with alpha: T0's alpha is 1 in the rule."""
    rng = np.random.default_rng(4)
    c0 = smooth((*SIZE, 3), 8, high=2.0).astype(np.float32)
    write_file(tmp_path / "t0.exr", c0, pixel_type="float")
    t1 = _exr_rgba(tmp_path / "t1.exr", rng, "float")
    w = _weights(tmp_path / "w.exr", 6)
    render(
        tmp_path / "t0.exr", tmp_path / "t1.exr", tmp_path / "w.exr", "-o", tmp_path / "c.exr", "--exr-type", "float"
    )
    got = read_back(tmp_path / "c.exr")
    colour, alpha = _expected((c0.astype(np.float64), np.ones((*SIZE, 1))), t1, w)
    np.testing.assert_allclose(got[..., :3], colour, rtol=0, atol=1e-5)
    np.testing.assert_allclose(got[..., 3:], alpha, rtol=0, atol=ATOL)


@pytest.mark.parametrize("bits", [8, 16])
def test_alpha_written_to_png_by_value(tmp_path, bits):
    """RGBA PNG in, RGBA PNG out at 8 and 16 bits: colour sRGB-encoded, alpha as plain codes."""
    rng = np.random.default_rng(bits)
    t0 = _png_rgba(tmp_path / "t0.png", rng, bits, False)
    t1 = _png_rgba(tmp_path / "t1.png", rng, bits, False)
    w = _weights(tmp_path / "w.exr", 7)
    render(tmp_path / "t0.png", tmp_path / "t1.png", tmp_path / "w.exr", "-o", tmp_path / "c.png", "--bit-depth", bits)
    got = read_codes(tmp_path / "c.png").astype(np.float64)
    colour, alpha = _expected(t0, t1, w)
    assert np.abs(got[..., :3] - codes(srgb_encode(colour), bits)).max() <= 1
    assert np.abs(got[..., 3:] - codes(alpha, bits)).max() <= 1
    assert np.mean(got[..., 3:] == codes(alpha, bits)) > 0.99
