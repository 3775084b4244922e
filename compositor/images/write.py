"""Writing one image file, atomically."""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from ..errors import RenderError
from ..tempfiles import done, temp_path_for, write_atomic
from .oiio_errors import error_text

_TYPES = {np.dtype(np.uint8): "uint8", np.dtype(np.uint16): "uint16", np.dtype(np.float32): "float"}


@dataclass(frozen=True)
class FileFormat:
    """How pixels are stored: OIIO type name, channel names and format attributes."""

    pixel_type: str  # "uint8", "uint16", "half", "float"
    attributes: tuple[tuple[str, object], ...] = field(default=())


def write_image(path: str, pixels: np.ndarray, fmt: FileFormat, channels: tuple[str, ...],
                metadata: tuple[tuple[str, object], ...] = ()) -> None:
    """Write ``pixels`` (``H x W x C``) to ``path`` under a temporary name, then rename."""
    import OpenImageIO as oiio

    if pixels.dtype not in _TYPES:
        raise TypeError(f"cannot write pixels of dtype {pixels.dtype}")
    if path.lower().endswith(".png"):
        _write_png(path, pixels, fmt, metadata)
        return
    h, w, c = pixels.shape
    spec = oiio.ImageSpec(w, h, c, oiio.TypeDesc(fmt.pixel_type))
    spec.channelnames = channels
    if len(channels) == 4:
        spec.alpha_channel = 3
    for name, value in metadata:
        _set_attribute(spec, name, value)
    for name, value in fmt.attributes:
        _set_attribute(spec, name, value)
    tmp = temp_path_for(path)
    out = oiio.ImageOutput.create(tmp)
    try:
        if out is None:
            raise RenderError(f"no writer for this file type ({error_text()})", path=path)
        if not out.open(tmp, spec):
            raise RenderError(f"cannot create the file ({error_text(out)})", path=path)
        ok = out.write_image(np.ascontiguousarray(pixels))
        closed = out.close()
        # Some writers report success and leave a short write (disk full) only in has_error.
        if not ok or not closed or out.has_error:
            raise RenderError(f"writing failed ({error_text(out)})", path=path)
        os.replace(tmp, path)
    finally:
        done(tmp)


def _set_attribute(spec, name: str, value) -> None:
    if isinstance(value, (bool, np.bool_)):
        spec.attribute(name, int(value))
    elif isinstance(value, (int, float, str)):
        spec.attribute(name, value)
    elif isinstance(value, tuple) and len(value) == 2 and all(isinstance(v, int) for v in value):
        import OpenImageIO as oiio

        spec.attribute(name, oiio.TypeDesc("rational"), value)
    elif isinstance(value, tuple) and value and all(isinstance(v, float) for v in value):
        import OpenImageIO as oiio

        spec.attribute(name, oiio.TypeDesc(f"float[{len(value)}]"), value)
    # Other attribute types (matrices, rationals, byte blobs) are format-specific; skipped.


def _write_png(path: str, pixels: np.ndarray, fmt: FileFormat, metadata) -> None:
    from .png import encode_png

    settings = dict(fmt.attributes)
    text = tuple((name, str(value)) for name, value in metadata if isinstance(value, (str, int, float)))
    data = encode_png(pixels, level=int(settings.get("png:compressionLevel", 1)),
                      srgb=bool(settings.get("png:sRGB", 0)), text=text)
    write_atomic(path, data)
