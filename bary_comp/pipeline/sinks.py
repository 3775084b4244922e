"""The output side of the frame renderer: where a frame's composite goes, band by band.

A sink takes one frame's composite as bands of rows in order (``write(y0, band)``; a whole
frame is one band from row 0) and finishes it with ``close()``: image files are encoded and
written as the rows come (under a temporary name, renamed on close), a video frame is
gathered and turned into the planes of the encoder's pixel format. ``abort()`` leaves nothing
behind. :func:`open_sink` picks the sink from the output plan.

A band is the blend's dict: ``composite`` (colour), ``alpha`` (or None) and ``result`` (the
array holding both), in the working space.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from bary_comp.colour.convert import Conversion
from bary_comp.colour.transfer import linear_to_srgb_uint8
from bary_comp.io.dtype import to_half, to_uint
from bary_comp.io.video_write import CODE_FORMATS, planes_from_codes, to_planes
from bary_comp.io.write import ImageWriter
from bary_comp.pipeline.output import OutputPlan


class FrameSink(Protocol):
    """Where one frame's composite goes."""

    def write(self, y0: int, band: dict) -> None: ...

    def close(self) -> list[np.ndarray] | None: ...

    def abort(self) -> None: ...


def _rgb(colour: np.ndarray) -> np.ndarray:
    """Colour as three contiguous channels (a grey composite is repeated)."""
    return np.repeat(colour, 3, axis=2) if colour.shape[2] == 1 else np.ascontiguousarray(colour)


def display_codes(out: OutputPlan, colour: np.ndarray) -> np.ndarray:
    """8-bit sRGB (or display/view) RGB codes of working-space colour, for video."""
    colour = _rgb(colour)
    return linear_to_srgb_uint8(colour) if out.fast_srgb8 else to_uint(out.from_working(colour), 8)


def encode_pixels(out: OutputPlan, band: dict) -> np.ndarray:
    """Pixels of a band as the output file stores them."""
    colour, alpha, result = band["composite"], band["alpha"], band["result"]
    if out.linear:
        if isinstance(out.from_working, Conversion) and out.from_working.kernel is None:
            pixels = result
        else:
            pixels = out.from_working(np.ascontiguousarray(colour))
            pixels = pixels if alpha is None else np.concatenate([pixels, alpha], axis=2)
        # Half files get half pixels: the writer then stores them as they are.
        assert out.file_format is not None, "an image output has a file format"
        return to_half(pixels) if out.file_format.pixel_type == "half" else pixels
    bits = out.bit_depth  # 8, 10, 12 (DPX) or 16
    if out.fast_srgb8:
        pixels = linear_to_srgb_uint8(colour)
    else:
        pixels = to_uint(out.from_working(np.ascontiguousarray(colour)), bits)
    if alpha is None:
        return pixels
    return np.concatenate([pixels, to_uint(alpha, bits)], axis=2)


def stored_dtype(out: OutputPlan) -> type[np.generic]:
    """The dtype :func:`encode_pixels` gives for an image output."""
    assert out.file_format is not None, "an image output has a file format"
    if out.linear:
        return np.float16 if out.file_format.pixel_type == "half" else np.float32
    return np.uint8 if out.bit_depth == 8 else np.uint16


class ImageFileSink:
    """One image file, encoded and written band by band as the rows come."""

    def __init__(self, out: OutputPlan, frame: int, width: int, height: int, names: tuple[str, ...], metadata: tuple):
        assert out.file_format is not None, "an image output has a file format"
        self._out = out
        self._writer: ImageWriter | None = ImageWriter(
            out.path(frame), width, height, names, out.file_format, metadata, dtype=stored_dtype(out), origin=out.origin
        )

    def write(self, y0: int, band: dict) -> None:
        assert self._writer is not None, "a closed sink takes no rows"
        self._writer.write_rows(y0, encode_pixels(self._out, band))

    def close(self) -> None:
        writer, self._writer = self._writer, None
        if writer is not None:
            writer.close()

    def abort(self) -> None:
        writer, self._writer = self._writer, None
        if writer is not None:
            writer.abort()


class VideoCodeSink:
    """A video frame in an 8-bit pixel format: each band becomes 8-bit sRGB codes at once (a
    quarter of the float composite), and the planes are made from the whole frame's codes."""

    def __init__(self, out: OutputPlan, width: int, height: int, pix_fmt: str, has_alpha: bool):
        self._out, self._pix_fmt, self._has_alpha = out, pix_fmt, has_alpha
        self._height, self._width = height, width
        self._codes: np.ndarray | None = None
        self._alpha: np.ndarray | None = None

    def write(self, y0: int, band: dict) -> None:
        colour = band["composite"]
        y1 = y0 + colour.shape[0]
        codes = display_codes(self._out, colour)
        alpha = to_uint(band["alpha"], 8) if self._has_alpha else None
        if y0 == 0 and y1 == self._height:  # a whole frame: its codes as they are
            self._codes, self._alpha = codes, alpha
            return
        if self._codes is None:
            self._codes = np.empty((self._height, self._width, 3), np.uint8)
            self._alpha = np.empty((self._height, self._width, 1), np.uint8) if self._has_alpha else None
        self._codes[y0:y1] = codes
        if self._alpha is not None:
            self._alpha[y0:y1] = alpha

    def close(self) -> list[np.ndarray]:
        assert self._codes is not None, "a video frame's rows were written"
        return planes_from_codes(self._codes, self._alpha, self._pix_fmt)

    def abort(self) -> None:
        """Nothing was written anywhere."""


class VideoPlaneSink:
    """A video frame in a deeper pixel format (10 or 16 bits): the planes are made from the
    whole frame's display-encoded float colour, gathered band by band (a whole frame given at
    once is converted without a copy)."""

    def __init__(self, out: OutputPlan, width: int, height: int, pix_fmt: str, has_alpha: bool):
        self._out, self._pix_fmt = out, pix_fmt
        self._size, self._has_alpha = (height, width), has_alpha
        self._colour: np.ndarray | None = None
        self._alpha: np.ndarray | None = None

    def write(self, y0: int, band: dict) -> None:
        colour, alpha = band["composite"], band["alpha"]
        height, width = self._size
        if y0 == 0 and colour.shape[0] == height:
            self._colour, self._alpha = colour, alpha
            return
        if self._colour is None:
            self._colour = np.empty((height, width, colour.shape[2]), np.float32)
            self._alpha = np.empty((height, width, 1), np.float32) if self._has_alpha else None
        y1 = y0 + colour.shape[0]
        self._colour[y0:y1] = colour
        if self._alpha is not None:
            self._alpha[y0:y1] = alpha

    def close(self) -> list[np.ndarray]:
        assert self._colour is not None, "a video frame's rows were written"
        return to_planes(self._out.from_working(_rgb(self._colour)), self._alpha, self._pix_fmt)

    def abort(self) -> None:
        """Nothing was written anywhere."""


def open_sink(
    out: OutputPlan,
    frame: int,
    width: int,
    height: int,
    *,
    names: tuple[str, ...],
    metadata: tuple,
    pix_fmt: str | None,
    has_alpha: bool,
) -> FrameSink:
    """The sink of one frame of ``out``: its image file, or its frame of the video."""
    if not out.is_video:
        return ImageFileSink(out, frame, width, height, names, metadata)
    assert pix_fmt is not None, "a video output has a pixel format"
    if pix_fmt in CODE_FORMATS:
        return VideoCodeSink(out, width, height, pix_fmt, has_alpha)
    return VideoPlaneSink(out, width, height, pix_fmt, has_alpha)
