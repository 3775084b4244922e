"""Writing one image file, atomically."""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, SupportsInt, cast

import numpy as np

from bary_comp.errors import RenderError
from bary_comp.io.oiio_errors import error_text
from bary_comp.io.png import PngStream
from bary_comp.io.tempfiles import done, temp_path_for

if TYPE_CHECKING:
    import OpenImageIO as oiio

_TYPES = {
    np.dtype(np.uint8): "uint8",
    np.dtype(np.uint16): "uint16",
    np.dtype(np.float16): "half",
    np.dtype(np.float32): "float",
}


@dataclass(frozen=True)
class FileFormat:
    """How pixels are stored: OIIO type name, channel names and format attributes."""

    pixel_type: str  # "uint8", "uint16", "half", "float"
    attributes: tuple[tuple[str, object], ...] = field(default=())


class ImageWriter:
    """Writes one image file row band by row band, under a temporary name renamed on
    :meth:`close`; :meth:`abort` (or leaving a ``with`` block through an exception) removes it.

    ``origin`` is the top-left pixel's absolute position, for formats that store one (EXR): the
    data window and the display window are both ``width x height`` at ``origin``."""

    def __init__(
        self,
        path: str,
        width: int,
        height: int,
        channels: tuple[str, ...],
        fmt: FileFormat,
        metadata: tuple[tuple[str, object], ...] = (),
        *,
        dtype=np.uint8,
        origin: tuple[int, int] = (0, 0),
    ):
        self.path = path
        self._top = origin[1]
        self._tmp = temp_path_for(path)
        self._png = path.lower().endswith(".png")
        self._out: PngStream | oiio.ImageOutput
        try:
            if self._png:
                settings = dict(fmt.attributes)
                text = tuple((n, str(v)) for n, v in metadata if isinstance(v, (str, int, float)))
                self._file = open(self._tmp, "wb")  # noqa: SIM115 - the writer owns it until close() or abort()
                self._out = PngStream(
                    self._file,
                    width,
                    height,
                    len(channels),
                    16 if dtype == np.uint16 else 8,
                    level=int(cast(SupportsInt, settings.get("png:compressionLevel", 1))),
                    srgb=bool(settings.get("png:sRGB", 0)),
                    text=text,
                )
            else:
                self._out = self._open_oiio(width, height, channels, fmt, metadata, origin)
        except BaseException as exc:
            if getattr(self, "_file", None) is not None:
                self._file.close()
            done(self._tmp)
            if isinstance(exc, OSError):
                raise RenderError(f"cannot create the file ({exc.strerror or exc})", path=path) from None
            raise

    def _open_oiio(self, width, height, channels, fmt, metadata, origin) -> oiio.ImageOutput:
        import OpenImageIO as oiio

        spec = oiio.ImageSpec(width, height, len(channels), oiio.TypeDesc(fmt.pixel_type))
        spec.x = spec.full_x = origin[0]
        spec.y = spec.full_y = origin[1]
        spec.channelnames = channels
        if len(channels) == 4:
            spec.alpha_channel = 3
        for name, value in metadata:
            _set_attribute(spec, name, value)
        for name, value in fmt.attributes:
            _set_attribute(spec, name, value)
        out = oiio.ImageOutput.create(self._tmp)
        if out is None:
            raise RenderError(f"no writer for this file type ({error_text()})", path=self.path)
        if not out.open(self._tmp, spec):
            raise RenderError(f"cannot create the file ({error_text(out)})", path=self.path)
        return out

    def write_rows(self, y: int, pixels: np.ndarray) -> None:
        """Write rows ``y .. y + len(pixels)`` (bands must come in order)."""
        if pixels.dtype not in _TYPES:
            raise TypeError(f"cannot write pixels of dtype {pixels.dtype}")
        out = self._out
        try:
            if isinstance(out, PngStream):
                out.write_rows(pixels)
            elif not out.write_scanlines(
                self._top + y, self._top + y + pixels.shape[0], 0, np.ascontiguousarray(pixels)
            ):
                raise RenderError(f"writing failed ({error_text(out)})", path=self.path)
        except OSError as exc:
            raise RenderError(f"writing failed ({exc.strerror or exc})", path=self.path) from None

    def close(self) -> None:
        out = self._out
        try:
            if isinstance(out, PngStream):
                out.finish()
                self._file.close()
            else:
                closed = out.close()
                # Some writers report success and leave a short write (disk full) only in has_error.
                if not closed or out.has_error:
                    raise RenderError(f"writing failed ({error_text(out)})", path=self.path)
            os.replace(self._tmp, self.path)
        except OSError as exc:
            raise RenderError(f"writing failed ({exc.strerror or exc})", path=self.path) from None
        finally:
            done(self._tmp)

    def abort(self) -> None:
        with contextlib.suppress(Exception):  # the file is removed whatever state its writer is in
            (self._file if isinstance(self._out, PngStream) else self._out).close()
        done(self._tmp)

    def __enter__(self) -> ImageWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def write_image(
    path: str,
    pixels: np.ndarray,
    fmt: FileFormat,
    channels: tuple[str, ...],
    metadata: tuple[tuple[str, object], ...] = (),
    *,
    origin: tuple[int, int] = (0, 0),
) -> None:
    """Write ``pixels`` (``H x W x C``) to ``path`` under a temporary name, then rename."""
    if pixels.dtype not in _TYPES:
        raise TypeError(f"cannot write pixels of dtype {pixels.dtype}")
    h, w, _ = pixels.shape
    with ImageWriter(path, w, h, channels, fmt, metadata, dtype=pixels.dtype, origin=origin) as writer:
        writer.write_rows(0, pixels)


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
    elif isinstance(value, bytes):  # DPX user data
        import OpenImageIO as oiio

        spec.attribute(name, oiio.TypeDesc(f"uint8[{len(value)}]"), np.frombuffer(value, np.uint8))
    # Other attribute types (matrices) are format-specific; skipped.
