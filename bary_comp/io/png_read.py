"""A fast PNG decode: inflate through ISA-L, unfilter through FFmpeg's PNG decoder.

zlib's inflate is most of a PNG decoder's time on rendered frames; ISA-L inflates the same
stream two to three times faster. The inflated, still-filtered scanlines go to FFmpeg's PNG
decoder (PyAV) as a *stored* deflate stream, which it copies instead of inflating, and it undoes
the row filters with SIMD code (a 1080p frame of Paeth rows: 7 ms, against libspng's 13 ms and
libpng's 20-36 ms) without holding the GIL, so that the workers decode their frames side by side
(libspng through pyspng holds it, and two workers' decodes took turns). The pixels are exactly
those that libpng gives for the original file; the CRCs of the original IHDR and IDAT chunks and
the stream's Adler-32 are checked here.

Only the plain layouts take this path: 8- and 16-bit grey, RGB and RGBA, not interlaced, without
a transparency key. ``decode`` returns None for the others (palette, 1/2/4-bit, grey + alpha,
Adam7, tRNS) and for streams with data past the image or without their end, which the caller
reads another way (OpenImageIO, with libpng's own tolerance).
"""

from __future__ import annotations

import struct
from collections.abc import Iterator

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
_CHANNELS = {0: 1, 2: 3, 6: 4}  # colour type -> channels, for the layouts this path takes
_STORED_BLOCK = 65535
_IEND = b"\0\0\0\0IEND\xaeB`\x82"


class PngError(ValueError):
    """The file is not a valid PNG (the message says what is wrong)."""


def _chunks(data: bytes) -> Iterator[tuple[bytes, memoryview]]:
    """(type, body) of each chunk up to IEND, with the CRCs of IHDR and IDAT checked."""
    from isal import isal_zlib

    view = memoryview(data)
    pos, end = len(SIGNATURE), len(data)
    while pos + 12 <= end:
        length, kind = struct.unpack_from(">I4s", data, pos)
        body_end = pos + 8 + length
        if body_end + 4 > end:
            raise PngError(f"the {kind.decode('latin-1')} chunk at byte {pos} is cut short (truncated file)")
        body = view[pos + 8 : body_end]
        if kind in (b"IHDR", b"IDAT"):
            (crc,) = struct.unpack_from(">I", data, body_end)
            if isal_zlib.crc32(body, isal_zlib.crc32(kind)) != crc:
                raise PngError(f"the {kind.decode()} chunk at byte {pos} is damaged (CRC mismatch)")
        yield kind, body
        if kind == b"IEND":
            return
        pos = body_end + 4
    raise PngError("the file ends before its IEND chunk (truncated file)")


def _stored_stream(raw: bytes) -> list[bytes | memoryview]:
    """``raw`` as a zlib stream of stored (uncompressed) blocks, as a list of byte pieces."""
    from isal import isal_zlib

    view, size = memoryview(raw), len(raw)
    pieces: list[bytes | memoryview] = [b"\x78\x01"]
    for start in range(0, size, _STORED_BLOCK):
        n = min(_STORED_BLOCK, size - start)
        pieces.append(struct.pack("<BHH", start + n >= size, n, n ^ 0xFFFF))
        pieces.append(view[start : start + n])
    pieces.append(struct.pack(">I", isal_zlib.adler32(raw)))
    return pieces


def decode(data: bytes) -> np.ndarray | None:
    """Pixels of a PNG file's bytes as stored: ``H x W x C`` uint8 or uint16 codes, channels in
    file order (grey, RGB or RGBA). None when the file's layout is not one this path takes.
    Raises :class:`PngError` for a damaged file."""
    from isal import isal_zlib

    if not data.startswith(SIGNATURE):
        raise PngError("not a PNG file (bad signature)")
    chunks = _chunks(data)
    kind, ihdr = next(chunks, (None, b""))
    if kind != b"IHDR" or len(ihdr) != 13:
        raise PngError("the file does not start with a valid IHDR chunk")
    width, height, bits, colour_type, _, _, interlace = struct.unpack(">IIBBBBB", ihdr)
    channels = _CHANNELS.get(colour_type)
    if channels is None or bits not in (8, 16) or interlace:
        return None
    idat = []
    for kind, body in chunks:
        if kind == b"IDAT":
            idat.append(body)
        elif kind == b"tRNS":
            return None
    expected = height * (1 + width * channels * bits // 8)
    inflater = isal_zlib.decompressobj()
    try:
        raw = inflater.decompress(b"".join(idat))
    except isal_zlib.error as exc:  # type: ignore[misc]  # isal's stub types error as an instance, not a class
        raise PngError(f"the image data is damaged ({exc})") from None
    if len(raw) < expected:
        raise PngError(f"the image data holds {len(raw)} bytes, not the {expected} its header says (truncated file)")
    if len(raw) > expected or not inflater.eof:
        return None  # extra data or an unfinished stream: libpng's own tolerance decides
    pieces = _stored_stream(raw)
    del raw
    length = sum(len(p) for p in pieces)
    crc = 0
    for piece in [b"IDAT", *pieces]:
        crc = isal_zlib.crc32(piece, crc)
    header = SIGNATURE + struct.pack(">I", 13) + b"IHDR" + bytes(ihdr) + data[29:33]
    stored = b"".join([header, struct.pack(">I", length), b"IDAT", *pieces, struct.pack(">I", crc), _IEND])
    del pieces
    pixels = _unfilter(stored)
    if pixels is not None and pixels.shape[:2] != (height, width):
        raise PngError(f"the image data decodes to {pixels.shape[1]}x{pixels.shape[0]} pixels, not {width}x{height}")
    return pixels  # None when the unfiltering library declines: the general reader decides


def _unfilter(stored: bytes) -> np.ndarray | None:
    import av

    decoder = av.CodecContext.create("png", "r")
    decoder.thread_count = 1  # one frame: FFmpeg's frame threads would only add start-up
    try:
        frames = decoder.decode(av.Packet(stored))
    except av.FFmpegError:
        return None  # a frame FFmpeg refuses (rows of over 2 GiB in all, say): the general reader decides
    if len(frames) != 1:
        return None
    pixels = frames[0].to_ndarray()  # 16-bit big-endian samples come back in native order
    return pixels.reshape(pixels.shape[:2] + (-1,))
