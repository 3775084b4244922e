"""Pixels of one frame, as stored, over the display window."""

from __future__ import annotations

import numpy as np

from bary_comp.errors import ImageReadError
from bary_comp.io import png_read
from bary_comp.io.channels import Selection
from bary_comp.io.dtype import to_float32
from bary_comp.io.oiio_errors import error_text
from bary_comp.io.probe import Part
from bary_comp.io.tile_rows import TileRows

_NATIVE_INT = {"uint8": 8, "uint16": 16}


def _open(path: str, part: Part):
    import OpenImageIO as oiio

    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(path, config)
    if inp is None:
        raise ImageReadError(f"cannot open ({error_text()})", path=path)
    if not inp.seek_subimage(part.index, 0):
        inp.close()
        raise ImageReadError(f"part {part.index} is missing ({error_text(inp)})", path=path)
    spec = inp.spec()
    if (spec.x, spec.y, spec.width, spec.height) != part.data_window:
        inp.close()
        raise ImageReadError("the file changed since it was checked (data window differs)", path=path)
    return inp


def pixel_format(selection: Selection, part: Part):
    """The type to read in: 8/16-bit codes as they are, 32-bit IDs as integers, half as half
    (converted to float32 in ``dtype``, faster than in the reader), else float."""
    import OpenImageIO as oiio

    types = {part.channel_types[i] if i < len(part.channel_types) else part.channel_types[0] for i in selection.indices}
    only = types.pop() if len(types) == 1 else None
    if selection.integer_ids:
        return oiio.UINT32
    if only == "half":
        return oiio.HALF
    native = _NATIVE_INT.get(only) if only is not None else None
    return {8: oiio.UINT8, 16: oiio.UINT16}.get(native, oiio.FLOAT) if native is not None else oiio.FLOAT


def _select(pixels, selection: Selection, first: int) -> np.ndarray:
    pixels = np.asarray(pixels)
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    local = tuple(i - first for i in selection.indices)
    if local != tuple(range(pixels.shape[2])):
        pixels = pixels[:, :, list(local)]
    if selection.integer_ids or pixels.dtype == np.float16:
        pixels = to_float32(pixels)
    return pixels


def _read_png(path: str, selection: Selection, part: Part) -> np.ndarray | None:
    """The selected channels of a plain PNG through the fast decoder; None for other files."""
    if not path.lower().endswith(".png"):
        return None
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except OSError as exc:
        raise ImageReadError(f"cannot open ({exc.strerror or exc})", path=path) from None
    try:
        pixels = png_read.decode(data)
    except png_read.PngError as exc:
        raise ImageReadError(str(exc), path=path) from None
    if pixels is None:
        return None
    if pixels.shape[1::-1] != part.data_window[2:] or pixels.shape[2] != len(part.channels):
        raise ImageReadError("the file changed since it was checked (its size or channels differ)", path=path)
    return _select(pixels, selection, 0)


def read_pixels(path: str, selection: Selection, part: Part) -> np.ndarray:
    """Read the selected channels of ``path`` over its display window.

    Returns uint8 or uint16 codes for 8- and 16-bit files (so decoding can be one table lookup),
    float32 otherwise. Pixels of the display window outside the data window are 0. Colour values
    are the stored ones: associated alpha is not applied on read.
    """
    pixels = _read_png(path, selection, part)
    if pixels is not None:
        return _place_in_display_window(pixels, part)
    inp = _open(path, part)
    try:
        first, last = min(selection.indices), max(selection.indices) + 1
        pixels = inp.read_image(part.index, 0, first, last, pixel_format(selection, part))
        if pixels is None or inp.has_error:
            raise ImageReadError(f"cannot read pixels ({error_text(inp)})", path=path)
    finally:
        inp.close()
    return _place_in_display_window(_select(pixels, selection, first), part)


class RowReader:
    """Reads bands of rows of one file's display window, in order, with the whole-frame
    reader's rule: pixels keep their absolute coordinates, and rows or columns of the display
    window outside the data window are 0 (a data window beside the display window gives zeros).

    Scanline files are read a band of scanlines at a time, tiled files a row of tiles at a time
    (:class:`~bary_comp.io.tile_rows.TileRows`); a plain PNG is decoded whole when opened
    (its codes are a fraction of the float frame)."""

    def __init__(self, path: str, selection: Selection, part: Part):
        self.path, self._selection, self._part = path, selection, part
        self._first = min(selection.indices)
        self._last = max(selection.indices) + 1
        self._format = pixel_format(selection, part)
        self._tiles = None
        png = _read_png(path, selection, part)
        self._decoded = None if png is None else _place_in_display_window(png, part)
        self._inp = _open(path, part) if self._decoded is None else None
        if self._inp is not None and part.tile_size is not None:
            self._tiles = TileRows(self._inp, part, self._first, self._last, self._format)

    def rows(self, y0: int, y1: int) -> np.ndarray:
        """Rows ``y0 .. y1`` of the display window (0 is its top row)."""
        if self._decoded is not None:
            return self._decoded[y0:y1]
        x, y, w, h = self._part.data_window
        fx, fy, fw, _ = self._part.display_window
        top, bottom = fy + y0, fy + y1  # absolute rows
        if (x, w) == (fx, fw) and y <= top and bottom <= y + h:
            return self._data_rows(top, bottom)
        out = np.zeros((y1 - y0, fw, len(self._selection.indices)), _result_dtype(self._format))
        r0, r1 = max(top, y), min(bottom, y + h)
        c0, c1 = max(fx, x), min(fx + fw, x + w)
        if r0 < r1 and c0 < c1:
            out[r0 - top : r1 - top, c0 - fx : c1 - fx] = self._data_rows(r0, r1)[:, c0 - x : c1 - x]
        return out

    def _data_rows(self, r0: int, r1: int) -> np.ndarray:
        """Absolute rows ``r0 .. r1`` of the data window, its whole width, selected channels."""
        assert self._inp is not None, "rows are read from the file only when the frame was not decoded whole"
        if self._tiles is not None:
            pixels = self._tiles.rows(r0, r1)
        else:
            pixels = self._inp.read_scanlines(self._part.index, 0, r0, r1, 0, self._first, self._last, self._format)
        if pixels is None or self._inp.has_error:
            what = "tiles" if self._tiles is not None else "scanlines"
            raise ImageReadError(
                f"cannot read the {what} of rows {r0}-{r1 - 1} ({error_text(self._inp)})", path=self.path
            )
        return _select(pixels, self._selection, self._first)

    def close(self) -> None:
        self._decoded = self._tiles = None
        if self._inp is not None:
            self._inp.close()


def _result_dtype(pixel_format) -> np.dtype:
    """What :func:`_select` returns for pixels read in ``pixel_format``."""
    import OpenImageIO as oiio

    if pixel_format == oiio.UINT8:
        return np.dtype(np.uint8)
    return np.dtype(np.uint16) if pixel_format == oiio.UINT16 else np.dtype(np.float32)


def _place_in_display_window(pixels: np.ndarray, part: Part) -> np.ndarray:
    x, y, w, h = part.data_window
    fx, fy, fw, fh = part.display_window
    if (x, y, w, h) == (fx, fy, fw, fh):
        return pixels
    out = np.zeros((fh, fw, pixels.shape[2]), dtype=pixels.dtype)
    x0, y0 = max(x, fx), max(y, fy)
    x1, y1 = min(x + w, fx + fw), min(y + h, fy + fh)
    if x0 < x1 and y0 < y1:
        out[y0 - fy : y1 - fy, x0 - fx : x1 - fx] = pixels[y0 - y : y1 - y, x0 - x : x1 - x]
    return out
