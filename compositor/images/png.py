"""A fast PNG writer: SUB prediction in numpy, deflate through ISA-L.

libpng with zlib spends most of a frame's time in deflate; ISA-L's deflate is about ten times
faster at level 1 and, with SUB prediction, gives files smaller than libpng's at zlib level 1.
Everything else about the file is plain PNG (ISO/IEC 15948): 8- or 16-bit grey, grey+alpha, RGB
or RGBA (straight alpha), an sRGB chunk when the pixels are sRGB-encoded, and metadata as
iTXt chunks. Levels 4-9 use zlib for smaller files at more CPU.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_COLOUR_TYPE = {1: 0, 2: 4, 3: 2, 4: 6}
_SUB = 1


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)))


def _text_chunk(key: str, value: str) -> bytes | None:
    keyword = "".join(ch for ch in key if 32 <= ord(ch) <= 126)[:79].strip()
    if not keyword:
        return None
    # iTXt: keyword, no compression, no language tag, no translated keyword, UTF-8 text.
    return _chunk(b"iTXt", keyword.encode("latin-1") + b"\0\0\0\0\0" + value.encode("utf-8"))


def sub_filtered(pixels: np.ndarray) -> np.ndarray:
    """Rows with a leading filter byte and each byte minus the byte one pixel to its left."""
    h, w, c = pixels.shape
    data = pixels.astype(">u2").view(np.uint8) if pixels.dtype == np.uint16 else pixels
    bpp = c * pixels.dtype.itemsize
    rows = np.ascontiguousarray(data).reshape(h, w * bpp)
    out = np.empty((h, w * bpp + 1), np.uint8)
    out[:, 0] = _SUB
    out[:, 1 : 1 + bpp] = rows[:, :bpp]
    np.subtract(rows[:, bpp:], rows[:, :-bpp], out=out[:, 1 + bpp :])
    return out


def deflate(data: bytes, level: int) -> bytes:
    if level <= 3:
        try:
            from isal import isal_zlib
        except ImportError:  # the zlib fallback gives the same file format, more slowly
            return zlib.compress(data, max(level, 0))
        return isal_zlib.compress(data, level)
    return zlib.compress(data, level)


def encode_png(pixels: np.ndarray, *, level: int = 1, srgb: bool = True,
               text: tuple[tuple[str, str], ...] = ()) -> bytes:
    """PNG file bytes of ``pixels`` (``H x W x C`` uint8 or uint16, C = 1..4)."""
    if pixels.dtype not in (np.uint8, np.uint16) or pixels.ndim != 3 or pixels.shape[2] not in _COLOUR_TYPE:
        raise ValueError(f"PNG takes H x W x 1-4 uint8/uint16 pixels, got {pixels.shape} {pixels.dtype}")
    h, w, c = pixels.shape
    bits = 16 if pixels.dtype == np.uint16 else 8
    parts = [_SIGNATURE, _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, bits, _COLOUR_TYPE[c], 0, 0, 0))]
    if srgb:
        parts.append(_chunk(b"sRGB", b"\0"))
    for key, value in text:
        chunk = _text_chunk(key, value)
        if chunk is not None:
            parts.append(chunk)
    parts.append(_chunk(b"IDAT", deflate(sub_filtered(pixels).tobytes(), level)))
    parts.append(_chunk(b"IEND", b""))
    return b"".join(parts)
