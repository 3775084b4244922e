"""Image headers: what a file holds, read without decoding its pixels."""

from __future__ import annotations

import os
from dataclasses import dataclass

from bary_comp.errors import ImageReadError, InputError
from bary_comp.io.exr_header import chunk_problem, level_modes
from bary_comp.io.formats import extension_of, formats_by_extension
from bary_comp.io.oiio_errors import error_text
from bary_comp.settings import DEFAULT_MAX_PIXELS

#: Files larger than this many pixels are refused before their pixels are allocated.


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
    tile_size: tuple[int, int] | None = None  # width, height of a tiled part; None: scanlines
    levels: str = "one level"  # of a tiled part: "one level", "mip-mapped" or "rip-mapped"
    line_order: str = ""  # EXR: "increasingY", "decreasingY" or "randomY"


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


def _levels(inp, index: int, exr_levels: tuple[str | None, ...]) -> str:
    """How a tiled part stores its levels: from the EXR header, else (TIFF) whether a second
    MIP level exists. Pixels are always read from level 0, the image itself."""
    stored = exr_levels[index] if index < len(exr_levels) else None
    if stored:
        return stored
    return "mip-mapped" if inp.seek_subimage(index, 1) else "one level"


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
        exr_levels = level_modes(path) if inp.format_name() == "openexr" else ()
        while inp.seek_subimage(index, 0):
            spec = inp.spec()
            if first is None:
                first = spec
            channel_types = tuple(str(t) for t in spec.channelformats) or (str(spec.format),) * spec.nchannels
            tiled = spec.tile_width > 0 and spec.tile_height > 0
            parts.append(
                Part(
                    index=index,
                    name=str(spec.getattribute("name") or ""),
                    channels=tuple(spec.channelnames),
                    channel_types=channel_types,
                    deep=bool(spec.deep),
                    data_window=(spec.x, spec.y, spec.width, spec.height),
                    display_window=(spec.full_x, spec.full_y, spec.full_width, spec.full_height),
                    tile_size=(spec.tile_width, spec.tile_height) if tiled else None,
                    levels=_levels(inp, index, exr_levels) if tiled else "one level",
                    line_order=str(spec.getattribute("openexr:lineOrder") or ""),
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
        # A file cut short reads its header fine and fails when its pixels are read: its chunks'
        # offsets say so now.
        problem = chunk_problem(path) if inp.format_name() == "openexr" else None
        if problem:
            raise InputError(problem, path=path)
        expected = formats_by_extension().get(extension_of(path))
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
