"""The one fact of an EXR header that OpenImageIO does not report: how tiled parts store levels.

OpenImageIO reads level 0 of any tiled part and lists MIP levels, but it reports a rip-mapped
part as one with several levels of the full size, so ``inspect`` reads the ``tiles`` attribute
(``tiledesc``: x size, y size, then a byte whose low four bits are the level mode) itself.
"""

from __future__ import annotations

_MAGIC = b"\x76\x2f\x31\x01"
_MULTIPART = 0x1000
_LEVEL_MODES = {0: "one level", 1: "mip-mapped", 2: "rip-mapped"}
_MAX_NAME = 256  # attribute names and types are at most 255 bytes (long-name files)


def _cstring(handle) -> bytes:
    out = bytearray()
    while len(out) < _MAX_NAME:
        byte = handle.read(1)
        if not byte:
            raise ValueError("header ends inside a name")
        if byte == b"\0":
            return bytes(out)
        out += byte
    raise ValueError("name too long")


def _header(handle) -> tuple[bool, str | None]:
    """Read one part's header: whether it held any attribute, and its level mode (None:
    scanline)."""
    mode, seen = None, False
    while True:
        name = _cstring(handle)
        if not name:
            return seen, mode
        seen = True
        kind = _cstring(handle)
        size = int.from_bytes(handle.read(4), "little", signed=True)
        if size < 0:
            raise ValueError("negative attribute size")
        if name == b"tiles" and kind == b"tiledesc" and size >= 9:
            value = handle.read(size)
            mode = _LEVEL_MODES.get(value[8] & 0x0F, "unknown level mode")
        else:
            handle.seek(size, 1)  # values can be large (Cryptomatte manifests): skip, not read


def level_modes(path: str) -> tuple[str | None, ...]:
    """Per part, ``"one level"``, ``"mip-mapped"`` or ``"rip-mapped"`` for tiled parts and None
    for scanline parts; empty when the header cannot be parsed (OpenImageIO reports why)."""
    try:
        with open(path, "rb") as handle:
            if handle.read(4) != _MAGIC:
                return ()
            flags = int.from_bytes(handle.read(4), "little")
            modes = []
            while True:
                seen, mode = _header(handle)
                if not seen:  # the empty header that closes a multi-part list
                    break
                modes.append(mode)
                if not flags & _MULTIPART:
                    break
            return tuple(modes)
    except (OSError, ValueError):
        return ()
