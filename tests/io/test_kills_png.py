"""Chunks of the PNG writer's files, parsed here with struct and zlib (mutants of
bary_comp/io/png.py that survived the rest of the suite: docs/testing.md)."""

import struct
import zlib

import numpy as np

from bary_comp.io.png import encode_png


def _chunks(data: bytes):
    pos = 8
    while pos < len(data):
        length, kind = struct.unpack_from(">I4s", data, pos)
        yield kind, data[pos + 8 : pos + 8 + length]
        pos += 12 + length


def test_text_keywords_keep_the_first_79_printable_characters():
    key = "k" * 60 + "\u00e9\t" + "v" * 40  # non-printable characters are dropped first
    data = encode_png(np.zeros((2, 3, 3), np.uint8), text=((key, "caf\u00e9"),))
    (body,) = [b for kind, b in _chunks(data) if kind == b"iTXt"]
    keyword, rest = body.split(b"\0", 1)
    assert keyword == ("k" * 60 + "v" * 19).encode("latin-1")
    assert rest == b"\0\0\0\0" + "caf\u00e9".encode("utf-8")


def test_rows_are_sub_filtered_and_inflate_to_the_pixels():
    pixels = np.random.default_rng(6).integers(0, 65536, (5, 4, 3)).astype(np.uint16)
    data = encode_png(pixels, level=6)
    raw = zlib.decompress(b"".join(b for kind, b in _chunks(data) if kind == b"IDAT"))
    rows = np.frombuffer(raw, np.uint8).reshape(5, 1 + 4 * 6)
    assert (rows[:, 0] == 1).all()  # filter type SUB on every row
    filtered = rows[:, 1:].astype(np.int64).reshape(5, 4, 6)
    unfiltered = np.cumsum(filtered, axis=1) % 256  # SUB adds the byte one pixel (6 bytes) to the left
    np.testing.assert_array_equal(unfiltered.astype(np.uint8).reshape(5, 4, 3, 2).view(">u2")[..., 0], pixels)
