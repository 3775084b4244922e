"""A fast PNG writer: SUB prediction in numpy, deflate through ISA-L.

libpng with zlib spends most of a frame's time in deflate; ISA-L's deflate is about ten times
faster at level 1 and, with SUB prediction, gives files smaller than libpng's at zlib level 1.
Everything else about the file is plain PNG (ISO/IEC 15948): 8- or 16-bit grey, grey+alpha, RGB
or RGBA (straight alpha), an sRGB chunk when the pixels are sRGB-encoded, and metadata as
iTXt chunks. Levels 4-9 use zlib for smaller files at more CPU.
"""

from __future__ import annotations

import io
import struct
import zlib

import numpy as np

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_COLOUR_TYPE = {1: 0, 2: 4, 3: 2, 4: 6}
_SUB = 1
_ROWS_PER_FEED = 16
_IDAT_BYTES = 1 << 18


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


def _compressor(level: int):
    if level <= 3:
        try:
            from isal import isal_zlib

            return isal_zlib.compressobj(level)
        except ImportError:  # zlib gives the same file format, more slowly
            pass
    return zlib.compressobj(level)


def _header(width: int, height: int, channels: int, bits: int, srgb: bool, text) -> bytes:
    parts = [_SIGNATURE, _chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bits, _COLOUR_TYPE[channels], 0, 0, 0))]
    if srgb:
        parts.append(_chunk(b"sRGB", b"\0"))
    for key, value in text:
        chunk = _text_chunk(key, value)
        if chunk is not None:
            parts.append(chunk)
    return b"".join(parts)


class PngStream:
    """Writes a PNG to a binary file object band by band (one IDAT chunk per band)."""

    def __init__(
        self,
        handle,
        width: int,
        height: int,
        channels: int,
        bits: int,
        *,
        level: int = 1,
        srgb: bool = True,
        text: tuple[tuple[str, str], ...] = (),
    ):
        if channels not in _COLOUR_TYPE or bits not in (8, 16):
            raise ValueError(f"PNG takes 1-4 channels of 8 or 16 bits, got {channels} of {bits}")
        self._handle = handle
        self._shape = (width, channels, np.uint16 if bits == 16 else np.uint8)
        self._deflate = _compressor(level)
        self._pending = bytearray()
        handle.write(_header(width, height, channels, bits, srgb, text))

    def write_rows(self, pixels: np.ndarray) -> None:
        width, channels, dtype = self._shape
        if pixels.dtype != dtype or pixels.shape[1:] != (width, channels):
            raise ValueError(f"rows of shape {pixels.shape} {pixels.dtype} do not fit this PNG")
        # Rows go to deflate in fixed groups and IDAT chunks have a fixed size, so the bytes of a
        # file do not depend on how its rows were handed over (whole or in bands).
        for y in range(0, pixels.shape[0], _ROWS_PER_FEED):
            # The filtered rows go to deflate as a buffer, without a bytes copy.
            self._pending += self._deflate.compress(sub_filtered(pixels[y : y + _ROWS_PER_FEED]))
            self._emit(final=False)

    def finish(self) -> None:
        """Write the last compressed data and the end of the file (the handle stays open)."""
        self._pending += self._deflate.flush()
        self._emit(final=True)
        self._handle.write(_chunk(b"IEND", b""))

    def _emit(self, *, final: bool) -> None:
        while len(self._pending) >= _IDAT_BYTES or (final and self._pending):
            # Written from a view of the pending bytes, with no copy into a chunk first.
            with memoryview(self._pending)[:_IDAT_BYTES] as data:
                self._handle.write(struct.pack(">I", len(data)) + b"IDAT")
                self._handle.write(data)
                self._handle.write(struct.pack(">I", zlib.crc32(data, zlib.crc32(b"IDAT"))))
            del self._pending[:_IDAT_BYTES]


def encode_png(
    pixels: np.ndarray, *, level: int = 1, srgb: bool = True, text: tuple[tuple[str, str], ...] = ()
) -> bytes:
    """PNG file bytes of ``pixels`` (``H x W x C`` uint8 or uint16, C = 1..4)."""
    if pixels.dtype not in (np.uint8, np.uint16) or pixels.ndim != 3 or pixels.shape[2] not in _COLOUR_TYPE:
        raise ValueError(f"PNG takes H x W x 1-4 uint8/uint16 pixels, got {pixels.shape} {pixels.dtype}")
    h, w, c = pixels.shape
    buffer = io.BytesIO()
    stream = PngStream(buffer, w, h, c, 16 if pixels.dtype == np.uint16 else 8, level=level, srgb=srgb, text=text)
    stream.write_rows(pixels)
    stream.finish()
    return buffer.getvalue()
