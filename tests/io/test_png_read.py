"""The fast PNG decoder: the same codes as libpng through OpenImageIO, or None, or a clear error."""

import struct
import zlib

import numpy as np
import pytest

from bary_comp.errors import ImageReadError
from bary_comp.io import png_read
from bary_comp.io.channels import select_channels
from bary_comp.io.probe import read_props
from bary_comp.io.read import RowReader, read_pixels
from tests.imagefiles import write_file

# libpng's filter flags as OpenImageIO's png:filter takes them; 0 lets libpng choose per row.
FILTERS = {"none": 8, "sub": 16, "up": 32, "avg": 64, "paeth": 128, "adaptive": 0}


def _chunk(kind: bytes, body: bytes) -> bytes:
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(body, zlib.crc32(kind)))


def _png(ihdr: tuple, rows: bytes, extra: bytes = b"") -> bytes:
    """A PNG from raw filtered scanlines; ``ihdr`` is (width, height, bits, colour type, interlace)."""
    width, height, bits, colour_type, interlace = ihdr
    header = struct.pack(">IIBBBBB", width, height, bits, colour_type, 0, 0, interlace)
    return (
        png_read.SIGNATURE
        + _chunk(b"IHDR", header)
        + extra
        + _chunk(b"IDAT", zlib.compress(rows))
        + _chunk(b"IEND", b"")
    )


def _libpng_codes(path) -> np.ndarray:
    import OpenImageIO as oiio

    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(str(path), config)
    spec = inp.spec()
    pixels = inp.read_image(oiio.UINT8 if str(spec.format) == "uint8" else oiio.UINT16)
    inp.close()
    return pixels.reshape(spec.height, spec.width, spec.nchannels)


def _pixels(shape, dtype, seed=0):
    top = np.iinfo(dtype).max
    # Smooth ramps plus noise, so that every filter has something to predict.
    h, w, c = shape
    ramp = np.linspace(0, top * 0.8, w)[None, :, None] + np.linspace(0, top * 0.1, h)[:, None, None]
    noise = np.random.default_rng(seed).integers(0, max(2, top // 8), size=shape)
    return np.clip(ramp + noise, 0, top).astype(dtype)


@pytest.mark.parametrize("channels", [1, 3, 4])
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
@pytest.mark.parametrize("filt", list(FILTERS))
def test_same_codes_as_libpng(tmp_path, channels, dtype, filt):
    pixels = _pixels((23, 41, channels), dtype, seed=channels)
    path = write_file(tmp_path / "a.png", pixels, attrs=[("png:filter", FILTERS[filt]), ("oiio:UnassociatedAlpha", 1)])
    got = png_read.decode(path.read_bytes())
    assert got.dtype == dtype and got.shape == pixels.shape
    np.testing.assert_array_equal(got, _libpng_codes(path))


def test_many_idat_chunks_and_wide_rows():
    rows = np.random.default_rng(3).integers(0, 256, size=(5, 1 + 3 * 30000), dtype=np.uint8)
    rows[:, 0] = 0  # filter None: the rows are the pixels
    stream = zlib.compress(rows.tobytes())
    header = struct.pack(">IIBBBBB", 30000, 5, 8, 2, 0, 0, 0)
    idat = b"".join(_chunk(b"IDAT", stream[i : i + 1000]) for i in range(0, len(stream), 1000))
    data = png_read.SIGNATURE + _chunk(b"IHDR", header) + idat + _chunk(b"IEND", b"")
    np.testing.assert_array_equal(png_read.decode(data), rows[:, 1:].reshape(5, 30000, 3))


@pytest.mark.parametrize(
    "ihdr,extra",
    [
        ((4, 2, 8, 3, 0), _chunk(b"PLTE", bytes(range(12)))),  # palette
        ((4, 2, 8, 4, 0), b""),  # grey + alpha
        ((4, 2, 1, 0, 0), b""),  # 1-bit grey
        ((4, 2, 8, 2, 1), b""),  # Adam7 interlaced
        ((4, 2, 8, 2, 0), _chunk(b"tRNS", b"\0\1\0\2\0\3")),  # RGB with a transparency key
    ],
    ids=["palette", "grey-alpha", "1-bit", "interlaced", "trns"],
)
def test_other_layouts_are_left_to_the_general_reader(ihdr, extra):
    assert png_read.decode(_png(ihdr, b"\0" * 64, extra)) is None


def _rgb_file(tmp_path):
    pixels = _pixels((16, 16, 3), np.uint8)
    return pixels, write_file(tmp_path / "a.png", pixels).read_bytes()


def _idat_offset(data: bytes) -> int:
    return data.index(b"IDAT") + 4


@pytest.mark.parametrize(
    "damage,message",
    [
        (lambda d: d[:-30], "truncated"),
        (lambda d: d[: _idat_offset(d) + 5] + bytes([d[_idat_offset(d) + 5] ^ 0xFF]) + d[_idat_offset(d) + 6 :], "CRC"),
        (lambda d: b"\x89PNX" + d[4:], "signature"),
    ],
    ids=["truncated", "crc", "signature"],
)
def test_damaged_files_raise(tmp_path, damage, message):
    _, data = _rgb_file(tmp_path)
    with pytest.raises(png_read.PngError, match=message):
        png_read.decode(damage(data))


def test_short_image_data_is_an_error():
    with pytest.raises(png_read.PngError, match="not the"):
        png_read.decode(_png((4, 4, 8, 2, 0), b"\0" * 13))


def test_streams_libpng_may_tolerate_are_left_to_it():
    rows = b"\0" + b"\1\2\3" * 4
    extra = _png((4, 1, 8, 2, 0), rows + b"\0" * 20)  # data past the last row
    assert png_read.decode(extra) is None
    stream = zlib.compress(rows)[:-4]  # no Adler-32: the stream never ends
    header = struct.pack(">IIBBBBB", 4, 1, 8, 2, 0, 0, 0)
    unfinished = png_read.SIGNATURE + _chunk(b"IHDR", header) + _chunk(b"IDAT", stream) + _chunk(b"IEND", b"")
    assert png_read.decode(unfinished) is None


def test_bad_adler32_is_an_error():
    rows = b"\0" + b"\1\2\3" * 4
    stream = zlib.compress(rows)
    header = struct.pack(">IIBBBBB", 4, 1, 8, 2, 0, 0, 0)
    data = (
        png_read.SIGNATURE
        + _chunk(b"IHDR", header)
        + _chunk(b"IDAT", stream[:-1] + bytes([stream[-1] ^ 1]))
        + _chunk(b"IEND", b"")
    )
    with pytest.raises(png_read.PngError, match="damaged"):
        png_read.decode(data)


def test_bad_deflate_stream_is_an_error():
    header = struct.pack(">IIBBBBB", 4, 1, 8, 0, 0, 0, 0)
    data = (
        png_read.SIGNATURE + _chunk(b"IHDR", header) + _chunk(b"IDAT", b"\x78\x9c\xff\xff\xff") + _chunk(b"IEND", b"")
    )
    with pytest.raises(png_read.PngError, match="damaged"):
        png_read.decode(data)


def _whole(path):
    props = read_props(str(path))
    part = props.parts[0]
    return props, part, select_channels(props, None, label="T1")


def test_read_pixels_and_row_bands_take_the_fast_path(tmp_path):
    pixels = _pixels((20, 9, 4), np.uint16)
    path = write_file(tmp_path / "a.png", pixels, attrs=[("oiio:UnassociatedAlpha", 1)])
    props, part, selection = _whole(path)
    whole = read_pixels(str(path), selection, part)
    np.testing.assert_array_equal(whole, pixels[:, :, list(selection.indices)])
    reader = RowReader(str(path), selection, part)
    try:
        bands = np.concatenate([reader.rows(y, min(20, y + 7)) for y in range(0, 20, 7)])
    finally:
        reader.close()
    np.testing.assert_array_equal(bands, whole)


def test_read_errors_name_the_file(tmp_path):
    pixels, data = _rgb_file(tmp_path)
    path = tmp_path / "b.png"
    path.write_bytes(data)
    props, part, selection = _whole(path)
    path.write_bytes(data[:-30])
    with pytest.raises(ImageReadError, match="truncated") as err:
        read_pixels(str(path), selection, part)
    assert str(path) in str(err.value)


def test_a_frame_ffmpeg_declines_goes_to_the_general_reader(tmp_path, monkeypatch):
    import av

    pixels = _pixels((12, 10, 3), np.uint8)
    path = write_file(tmp_path / "a.png", pixels)
    props, part, selection = _whole(path)

    class Refusing:
        thread_count = 0

        def decode(self, packet):
            raise av.InvalidDataError(1094995529, "Invalid data found when processing input")

    monkeypatch.setattr(av.CodecContext, "create", lambda *args: Refusing())
    assert png_read.decode(path.read_bytes()) is None
    np.testing.assert_array_equal(read_pixels(str(path), selection, part), pixels)


#: FFmpeg's PNG encoder (PyAV, in process): its pixel format by (channels, dtype).
_FFMPEG_FORMATS = {
    (1, np.uint8): "gray",
    (3, np.uint8): "rgb24",
    (4, np.uint8): "rgba",
    (1, np.uint16): "gray16be",
    (3, np.uint16): "rgb48be",
    (4, np.uint16): "rgba64be",
}


@pytest.mark.parametrize("channels", [1, 3, 4])
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
@pytest.mark.parametrize("pred", ["none", "sub", "up", "avg", "paeth", "mixed"])
def test_files_ffmpeg_wrote_give_libpngs_codes(tmp_path, channels, dtype, pred):
    import av

    pixels = _pixels((19, 37, channels), dtype, seed=7 + channels)
    encoder = av.CodecContext.create("png", "w")
    encoder.width, encoder.height = 37, 19
    encoder.pix_fmt = _FFMPEG_FORMATS[channels, dtype]
    encoder.options = {"pred": pred}
    frame = av.VideoFrame.from_ndarray(pixels if channels > 1 else pixels[:, :, 0], format=encoder.pix_fmt)
    path = tmp_path / "ffmpeg.png"
    path.write_bytes(b"".join(bytes(p) for p in [*encoder.encode(frame), *encoder.encode(None)]))
    got = png_read.decode(path.read_bytes())
    assert got is not None and got.dtype == dtype
    np.testing.assert_array_equal(got, _libpng_codes(path))
    np.testing.assert_array_equal(got, pixels)
