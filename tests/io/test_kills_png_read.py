"""The PNG decoder against the codes written here, not against another decoder (mutants of
bary_comp/io/png_read.py that survived the rest of the suite: docs/testing.md)."""

import zlib

import numpy as np
import pytest

from bary_comp.io import png_read
from tests.imagefiles import write_file


@pytest.mark.parametrize("channels", [1, 3, 4])
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
def test_decoder_gives_the_stored_codes(tmp_path, channels, dtype):
    top = np.iinfo(dtype).max
    codes = np.random.default_rng(channels).integers(0, top + 1, (5, 7, channels)).astype(dtype)
    path = write_file(tmp_path / "p.png", codes, attrs=(("oiio:UnassociatedAlpha", 1),))
    got = png_read.decode(path.read_bytes())
    assert got is not None and got.dtype == dtype
    np.testing.assert_array_equal(got, codes)


@pytest.mark.parametrize("size", [1, 65535, 65536, 3 * 65535 + 7])  # a PNG has 1 byte or more
def test_stored_stream_is_a_whole_zlib_stream(size):
    # FFmpeg's decoder stops once it has every row, so it would take a stream without its last
    # block's true length or its Adler-32; zlib itself checks both.
    raw = np.random.default_rng(size).integers(0, 256, size, dtype=np.uint8).tobytes()
    inflater = zlib.decompressobj()
    assert inflater.decompress(b"".join(png_read._stored_stream(raw))) == raw
    assert inflater.eof and inflater.unused_data == b""
