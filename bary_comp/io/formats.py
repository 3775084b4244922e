"""Which file formats bary-comp reads and writes, by extension: the one table the readers, the
writers, the sequence scanner and the output plan consult.

Image formats are whatever OpenImageIO reads (its own extension list); video containers are the
four bary-comp decodes and encodes, each with its default codec and the codecs it may hold.
"""

from __future__ import annotations

import os
from functools import lru_cache

import OpenImageIO as oiio

#: Container extension -> (default codec, codecs it may hold).
CONTAINERS = {
    ".mp4": ("h264", ("h264", "h265")),
    ".mov": ("prores", ("prores", "prores4444", "h264", "h265")),
    ".webm": ("vp9", ("vp9",)),
    ".mkv": ("ffv1", ("ffv1", "h264", "h265", "vp9", "prores", "prores4444")),
}

VIDEO_EXTENSIONS = frozenset(CONTAINERS)

# OpenImageIO's pseudo-formats that name no file on disk.
_NOT_FILES = frozenset({".null", ".nul", ".term"})


def extension_of(path: str) -> str:
    """The lower-case extension with its dot (``"c.0001.EXR"`` -> ``".exr"``)."""
    return os.path.splitext(path)[1].lower()


@lru_cache(maxsize=1)
def formats_by_extension() -> dict[str, str]:
    """Extension (with the dot) -> OpenImageIO format name."""
    table: dict[str, str] = {}
    for entry in oiio.get_string_attribute("extension_list").split(";"):
        fmt, _, names = entry.partition(":")
        for n in names.split(","):
            if n:
                table.setdefault("." + n.lower(), fmt)
    return table


@lru_cache(maxsize=1)
def image_extensions() -> frozenset[str]:
    """Lower-case extensions (with the dot) of every format OpenImageIO reads."""
    return frozenset(formats_by_extension()) - _NOT_FILES


def is_image_name(name: str) -> bool:
    return extension_of(name) in image_extensions()


def is_video_name(path: str) -> bool:
    return extension_of(path) in VIDEO_EXTENSIONS
