"""Pixels of one frame, as stored, over the display window."""

from __future__ import annotations

import numpy as np

from ..errors import ImageReadError
from .channels import Selection
from .oiio_errors import error_text
from .probe import Part

_NATIVE_INT = {"uint8": 8, "uint16": 16}


def read_pixels(path: str, selection: Selection, part: Part) -> np.ndarray:
    """Read the selected channels of ``path`` over its display window.

    Returns uint8 or uint16 codes for 8- and 16-bit files (so decoding can be one table lookup),
    float32 otherwise. Pixels of the display window outside the data window are 0. Colour values
    are the stored ones: associated alpha is not applied on read.
    """
    import OpenImageIO as oiio

    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(path, config)
    if inp is None:
        raise ImageReadError(f"cannot open ({error_text()})", path=path)
    try:
        if not inp.seek_subimage(part.index, 0):
            raise ImageReadError(f"part {part.index} is missing ({error_text(inp)})", path=path)
        spec = inp.spec()
        if (spec.x, spec.y, spec.width, spec.height) != part.data_window:
            raise ImageReadError("the file changed since it was checked (data window differs)", path=path)
        types = {part.channel_types[i] if i < len(part.channel_types) else part.channel_types[0] for i in selection.indices}
        bits = _NATIVE_INT.get(types.pop()) if len(types) == 1 else None
        if selection.integer_ids:
            fmt = oiio.UINT32
        elif bits == 8:
            fmt = oiio.UINT8
        elif bits == 16:
            fmt = oiio.UINT16
        else:
            fmt = oiio.FLOAT
        first, last = min(selection.indices), max(selection.indices) + 1
        pixels = inp.read_image(part.index, 0, first, last, fmt)
        if pixels is None or inp.has_error:
            raise ImageReadError(f"cannot read pixels ({error_text(inp)})", path=path)
    finally:
        inp.close()
    pixels = np.asarray(pixels)
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    local = tuple(i - first for i in selection.indices)
    if local != tuple(range(pixels.shape[2])):
        pixels = pixels[:, :, list(local)]
    if selection.integer_ids:
        pixels = pixels.astype(np.float32)
    return _place_in_display_window(pixels, part)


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
