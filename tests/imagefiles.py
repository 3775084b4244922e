"""Writing test images with OpenImageIO (not through the code under test)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def write_file(path, pixels: np.ndarray, *, pixel_type: str | None = None, channels=None, attrs=(), spec_edit=None):
    import OpenImageIO as oiio

    pixels = np.asarray(pixels)
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    h, w, c = pixels.shape
    if pixel_type is None:
        pixel_type = {np.dtype(np.uint8): "uint8", np.dtype(np.uint16): "uint16"}.get(pixels.dtype, "float")
    spec = oiio.ImageSpec(w, h, c, oiio.TypeDesc(pixel_type))
    if channels:
        spec.channelnames = tuple(channels)
    for name, value in attrs:
        spec.attribute(name, value)
    if spec_edit:
        spec_edit(spec)
    os.makedirs(os.path.dirname(str(path)) or ".", exist_ok=True)
    out = oiio.ImageOutput.create(str(path))
    assert out is not None, oiio.geterror()
    assert out.open(str(path), spec), out.geterror()
    assert out.write_image(pixels), out.geterror()
    out.close()
    return Path(path)


def write_sequence(folder, name: str, frames: dict, ext: str = "png", pad: int = 4, **kw):
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for f, pixels in frames.items():
        write_file(folder / f"{name}.{f:0{pad}d}.{ext}", pixels, **kw)
    return folder


def read_file(path) -> np.ndarray:
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    assert inp is not None, oiio.geterror()
    fmt = {"uint8": oiio.UINT8, "uint16": oiio.UINT16}.get(str(inp.spec().format), oiio.FLOAT)
    px = inp.read_image(fmt)
    inp.close()
    return px


def srgb_decode(x):
    x = np.asarray(x, np.float64)
    return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4)


def srgb_encode(x):
    x = np.clip(np.asarray(x, np.float64), 0, None)
    return np.where(x <= 0.0031308, x * 12.92, 1.055 * x ** (1 / 2.4) - 0.055)


def write_raw_png(path, rows: np.ndarray, *, color_type: int, bit_depth: int, palette=None, trns=None):
    """A PNG written byte by byte, for layouts OIIO cannot write (palette, 1/2/4-bit grey).

    ``rows`` holds the sample values (palette indices or grey levels), ``H x W`` (or ``H x W x C``).
    """
    import struct
    import zlib

    rows = np.asarray(rows)
    h, w = rows.shape[:2]

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    raw = bytearray()
    for y in range(h):
        raw.append(0)
        if bit_depth < 8:
            line = rows[y].reshape(-1)
            per_byte = 8 // bit_depth
            padded = np.zeros(-(-w // per_byte) * per_byte, np.uint8)
            padded[:w] = line
            for i in range(0, len(padded), per_byte):
                byte = 0
                for v in padded[i : i + per_byte]:
                    byte = (byte << bit_depth) | int(v)
                raw.append(byte)
        elif bit_depth == 16:
            raw += rows[y].astype(">u2").tobytes()
        else:
            raw += rows[y].astype(np.uint8).tobytes()
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, bit_depth, color_type, 0, 0, 0))
    if palette is not None:
        data += chunk(b"PLTE", bytes(np.asarray(palette, np.uint8).reshape(-1)))
    if trns is not None:
        data += chunk(b"tRNS", bytes(trns))
    data += chunk(b"IDAT", zlib.compress(bytes(raw))) + chunk(b"IEND", b"")
    Path(path).write_bytes(data)
    return Path(path)
