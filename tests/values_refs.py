"""Shared pieces of the value tests (tests/test_values_*.py).

Every expected value is computed here with numpy on the values stored in the files, or with
OpenImageIO (and the OCIO inside it) called directly; nothing here calls the code under test
except ``render``, which runs the command line whose output the tests check.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from bary_comp.cli.app import render_app

_runner = CliRunner()

# Adam7 passes: (first row, first column, row step, column step).
_ADAM7 = ((0, 0, 8, 8), (0, 4, 8, 8), (4, 0, 8, 4), (0, 2, 4, 4), (2, 0, 4, 2), (0, 1, 2, 2), (1, 0, 2, 1))


def render(*args) -> str:
    """Run ``bary-comp`` with ``args``; it must succeed without a traceback. Returns its output."""
    result = _runner.invoke(render_app, [str(a) for a in args])
    assert "Traceback" not in (result.output or ""), result.output
    assert result.exit_code == 0, result.output
    return result.output


def _chunk(kind: bytes, body: bytes) -> bytes:
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(body, zlib.crc32(kind)))


def write_png(path, samples: np.ndarray, *, color_type: int, palette=None, trns=None, interlace: bool = False) -> Path:
    """An 8- or 16-bit PNG (by ``samples``' dtype) written byte by byte, without the code under test
    and without OpenImageIO (which writes neither palettes, nor grey + alpha as given, nor Adam7).

    ``samples`` is ``H x W x C`` in the file's channel order (grey, grey+alpha, RGB, RGBA, or
    palette indices with C = 1)."""
    samples = np.asarray(samples)
    if samples.ndim == 2:
        samples = samples[:, :, None]
    h, w = samples.shape[:2]
    bits = 16 if samples.dtype == np.uint16 else 8
    big_endian = samples.astype(">u2") if bits == 16 else samples.astype(np.uint8)
    passes = _ADAM7 if interlace else ((0, 0, 1, 1),)
    raw = bytearray()
    for y0, x0, dy, dx in passes:
        sub = big_endian[y0::dy, x0::dx]
        if sub.size == 0:
            continue  # an empty pass has no rows at all, not even filter bytes
        for row in sub:
            raw.append(0)  # filter type None: the bytes are the samples
            raw += row.tobytes()
    header = struct.pack(">IIBBBBB", w, h, bits, color_type, 0, 0, int(interlace))
    data = b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header)
    if palette is not None:
        data += _chunk(b"PLTE", bytes(np.asarray(palette, np.uint8).reshape(-1)))
    if trns is not None:
        data += _chunk(b"tRNS", bytes(np.asarray(trns, np.uint8).reshape(-1)))
    data += _chunk(b"IDAT", zlib.compress(bytes(raw))) + _chunk(b"IEND", b"")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_bytes(data)
    return Path(path)


def read_back(path, *, channels: int | None = None) -> np.ndarray:
    """A file's pixels as OpenImageIO decodes them, as float64 (integers normalised by OIIO
    itself), colour as stored (straight alpha), ``H x W x C``."""
    import OpenImageIO as oiio

    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(str(path), config)
    assert inp is not None, oiio.geterror()
    spec = inp.spec()
    pixels = inp.read_image(0, 0, 0, channels or spec.nchannels, oiio.FLOAT)
    inp.close()
    return np.asarray(pixels, np.float64).reshape(spec.height, spec.width, -1)


def read_codes(path) -> np.ndarray:
    """A file's pixels in its own integer type (uint8/uint16) or float, as OIIO reads them."""
    import OpenImageIO as oiio

    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(str(path), config)
    assert inp is not None, oiio.geterror()
    spec = inp.spec()
    fmt = {"uint8": oiio.UINT8, "uint16": oiio.UINT16}.get(str(spec.format), oiio.FLOAT)
    pixels = inp.read_image(fmt)
    inp.close()
    return np.asarray(pixels).reshape(spec.height, spec.width, -1)


def spec_of(path):
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    assert inp is not None, oiio.geterror()
    spec = inp.spec()
    inp.close()
    return spec


def srgb_decode(x) -> np.ndarray:
    """IEC 61966-2-1, in float64."""
    x = np.asarray(x, np.float64)
    return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4)


def srgb_encode(x) -> np.ndarray:
    x = np.clip(np.asarray(x, np.float64), 0, None)
    return np.where(x <= 0.0031308, x * 12.92, 1.055 * x ** (1 / 2.4) - 0.055)


def blend(t0, t1, w) -> np.ndarray:
    """C = T0 + W (T1 - T0), in float64."""
    t0, t1, w = (np.asarray(a, np.float64) for a in (t0, t1, w))
    return t0 + w * (t1 - t0)


def codes(values, bits: int) -> np.ndarray:
    """Values in [0, 1] as the nearest ``bits``-bit codes (clipped)."""
    top = 2**bits - 1
    return np.rint(np.clip(np.asarray(values, np.float64), 0, 1) * top)


def ocio_convert(values: np.ndarray, src: str, dst: str) -> np.ndarray:
    """OCIO's own conversion (through OpenImageIO) of RGB values from ``src`` to ``dst``."""
    import OpenImageIO as oiio

    buf = oiio.ImageBufAlgo.colorconvert(oiio.ImageBuf(np.ascontiguousarray(values, np.float32)), src, dst, False)
    assert not buf.has_error, buf.geterror()
    return np.asarray(buf.get_pixels(oiio.FLOAT), np.float64)


def ocio_display(values: np.ndarray, src: str, display: str, view: str) -> np.ndarray:
    """OCIO's display/view transform (through OpenImageIO) of scene-linear ``src`` values."""
    import OpenImageIO as oiio

    buf = oiio.ImageBufAlgo.ociodisplay(oiio.ImageBuf(np.ascontiguousarray(values, np.float32)), display, view, src)
    assert not buf.has_error, buf.geterror()
    return np.asarray(buf.get_pixels(oiio.FLOAT), np.float64)


def smooth(shape, seed: int, *, low: float = 0.05, high: float = 0.95, noise: float = 0.02) -> np.ndarray:
    """A float64 picture of smooth ramps plus a little noise in [low, high], ``H x W x C``:
    every channel different, so a swapped or repeated channel shows."""
    h, w, c = shape
    y, x = np.mgrid[0:h, 0:w] / max(h, w)
    rng = np.random.default_rng(seed)
    planes = [0.5 + 0.4 * np.sin(3.0 * x * (k + 1) + 2.0 * y + seed + k) for k in range(c)]
    pic = np.stack(planes, axis=2) + rng.normal(0, noise, (h, w, c))
    return low + (high - low) * np.clip(pic, 0, 1)
