"""Image headers: what a file holds, read without decoding its pixels."""

from __future__ import annotations

import os
from dataclasses import dataclass

from ..errors import ImageReadError, InputError
from .oiio_errors import error_text

#: Files larger than this many pixels are refused before their pixels are allocated.
DEFAULT_MAX_PIXELS = 100_000_000


@dataclass(frozen=True)
class Part:
    """One subimage (EXR part) of a file."""

    index: int
    name: str
    channels: tuple[str, ...]
    channel_types: tuple[str, ...]
    deep: bool
    data_window: tuple[int, int, int, int]  # x, y, width, height
    display_window: tuple[int, int, int, int]


@dataclass(frozen=True)
class ImageProps:
    """The header of one image file."""

    path: str
    format_name: str
    parts: tuple[Part, ...]
    colorspace: str | None  # oiio:ColorSpace as the file (or its reader) states it
    chromaticities: tuple[float, ...] | None
    fps: float | None
    bits_per_sample: int
    attributes: tuple[tuple[str, object], ...]  # first part's metadata, for carrying over

    @property
    def width(self) -> int:
        return self.parts[0].display_window[2]

    @property
    def height(self) -> int:
        return self.parts[0].display_window[3]


def _fps(value) -> float | None:
    if value is None:
        return None
    try:
        if isinstance(value, tuple):
            num, den = value
            return float(num) / float(den) if den else None
        return float(value)
    except (TypeError, ValueError, ZeroDivisionError):
        return None


def read_props(path: str, *, max_pixels: int = DEFAULT_MAX_PIXELS) -> ImageProps:
    """Read the header of ``path``; raise InputError naming the file when it is no usable image."""
    import OpenImageIO as oiio

    if not os.path.exists(path):
        raise InputError("file not found", path=path)
    if os.path.isfile(path) and os.path.getsize(path) == 0:
        raise InputError("file is empty", path=path)
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise InputError(f"not a readable image ({error_text()})", path=path)
    try:
        parts = []
        index = 0
        first = None
        while inp.seek_subimage(index, 0):
            spec = inp.spec()
            if first is None:
                first = spec
            channel_types = tuple(str(t) for t in spec.channelformats) or (str(spec.format),) * spec.nchannels
            parts.append(
                Part(
                    index=index,
                    name=str(spec.getattribute("name") or ""),
                    channels=tuple(spec.channelnames),
                    channel_types=channel_types,
                    deep=bool(spec.deep),
                    data_window=(spec.x, spec.y, spec.width, spec.height),
                    display_window=(spec.full_x, spec.full_y, spec.full_width, spec.full_height),
                )
            )
            index += 1
        if first is None:
            raise InputError(f"no image in file ({error_text(inp)})", path=path)
        for part in parts:
            for w_, h_ in (part.data_window[2:], part.display_window[2:]):
                if w_ <= 0 or h_ <= 0:
                    raise InputError(f"image has no pixels ({w_}x{h_})", path=path)
                if w_ * h_ > max_pixels:
                    raise InputError(
                        f"image of {w_}x{h_} pixels is over the limit of {max_pixels} pixels (--max-pixels)",
                        path=path,
                    )
        from ..sequence import formats_by_extension

        expected = formats_by_extension().get(os.path.splitext(path)[1].lower())
        if expected and inp.format_name() != expected:
            raise InputError(
                f"the file is {inp.format_name().upper()} data but its name says {expected.upper()}; rename it",
                path=path,
            )
        attributes = tuple((p.name, p.value) for p in first.extra_attribs)
        chroma = first.getattribute("chromaticities")
        return ImageProps(
            path=path,
            format_name=inp.format_name(),
            parts=tuple(parts),
            colorspace=first.getattribute("oiio:ColorSpace") or None,
            chromaticities=tuple(float(c) for c in chroma) if chroma else None,
            fps=_fps(first.getattribute("FramesPerSecond")),
            bits_per_sample=int(first.getattribute("oiio:BitsPerSample") or first.format.size() * 8),
            attributes=attributes,
        )
    except ImageReadError as exc:
        raise InputError(exc.message, path=path) from None
    finally:
        inp.close()
