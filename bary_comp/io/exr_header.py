"""What an EXR header and offset table tell that OpenImageIO does not report.

- How tiled parts store levels: OpenImageIO reads level 0 of any tiled part and lists MIP levels,
  but it reports a rip-mapped part as one with several levels of the full size, so ``inspect``
  reads the ``tiles`` attribute (``tiledesc``: x size, y size, then a byte whose low four bits
  are the level mode and the next four the rounding mode) itself.
- Whether every chunk (a block of scanlines, or a tile) lies inside the file: the offset table
  after the headers holds one byte offset per chunk, which OpenImageIO reads only when the
  pixels are read. A file cut short (a copy or a render that stopped) has chunks past its end;
  checking the table, and the size of the last chunk in the file, costs a few kilobytes of
  reading per file, so the pre-flight finds it before frame one.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

_MAGIC = b"\x76\x2f\x31\x01"
_MULTIPART = 0x1000
_LEVEL_MODES = {0: "one level", 1: "mip-mapped", 2: "rip-mapped"}
_MAX_NAME = 256  # attribute names and types are at most 255 bytes (long-name files)
# Scanlines per chunk by compression (NONE, RLE, ZIPS, ZIP, PIZ, PXR24, B44, B44A, DWAA, DWAB).
_LINES_PER_CHUNK = {0: 1, 1: 1, 2: 1, 3: 16, 4: 32, 5: 16, 6: 32, 7: 32, 8: 32, 9: 256}
_MAX_CHUNKS = 1 << 24  # a header asking for more is not one this check reads


@dataclass(frozen=True)
class _Part:
    """The attributes of one part's header that locate its chunks."""

    data_window: tuple[int, int, int, int] | None = None  # xmin, ymin, xmax, ymax (inclusive)
    compression: int | None = None
    tiles: tuple[int, int, int, int] | None = None  # x size, y size, level mode, rounding mode
    kind: str | None = None  # "scanlineimage", "tiledimage", "deepscanline", "deeptile"
    chunk_count: int | None = None

    @property
    def level_mode(self) -> str | None:
        return None if self.tiles is None else _LEVEL_MODES.get(self.tiles[2], "unknown level mode")

    @property
    def deep(self) -> bool:
        return bool(self.kind and self.kind.startswith("deep"))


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


def _int(data: bytes, at: int = 0, size: int = 4, signed: bool = True) -> int:
    return int.from_bytes(data[at : at + size], "little", signed=signed)


def _header(handle) -> _Part | None:
    """Read one part's header; None for the empty header that closes a multi-part list."""
    values: dict[str, object] = {}
    seen = False
    while True:
        name = _cstring(handle)
        if not name:
            return _Part(**values) if seen else None  # type: ignore[arg-type]  # the fields named below
        seen = True
        kind = _cstring(handle)
        size = _int(handle.read(4))
        if size < 0:
            raise ValueError("negative attribute size")
        if (name, kind) == (b"tiles", b"tiledesc") and size >= 9:
            value = handle.read(size)
            values["tiles"] = (_int(value, 0, 4, False), _int(value, 4, 4, False), value[8] & 0x0F, value[8] >> 4)
        elif (name, kind) == (b"dataWindow", b"box2i") and size == 16:
            value = handle.read(size)
            values["data_window"] = tuple(_int(value, 4 * i) for i in range(4))
        elif (name, kind) == (b"compression", b"compression") and size == 1:
            values["compression"] = handle.read(1)[0]
        elif (name, kind) == (b"type", b"string"):
            values["kind"] = handle.read(size).decode("latin-1")
        elif (name, kind) == (b"chunkCount", b"int") and size == 4:
            values["chunk_count"] = _int(handle.read(4))
        else:
            handle.seek(size, 1)  # values can be large (Cryptomatte manifests): skip, not read


def _parts(handle) -> tuple[list[_Part], bool]:
    """Every part's header, and whether the file is multi-part; the handle is then at the first
    offset table."""
    if handle.read(4) != _MAGIC:
        raise ValueError("not an EXR")
    flags = _int(handle.read(4), signed=False)
    multipart = bool(flags & _MULTIPART)
    parts = []
    while True:
        part = _header(handle)
        if part is None:  # the empty header that closes a multi-part list
            break
        parts.append(part)
        if not multipart:
            break
    return parts, multipart


def level_modes(path: str) -> tuple[str | None, ...]:
    """Per part, ``"one level"``, ``"mip-mapped"`` or ``"rip-mapped"`` for tiled parts and None
    for scanline parts; empty when the header cannot be parsed (OpenImageIO reports why)."""
    try:
        with open(path, "rb") as handle:
            parts, _ = _parts(handle)
    except (OSError, ValueError):
        return ()
    return tuple(part.level_mode for part in parts)


def _level_sizes(size: int, levels: int, rounding: int) -> list[int]:
    return [max(1, (size + (1 << k) - 1) >> k if rounding else size >> k) for k in range(levels)]


def _level_count(size: int, rounding: int) -> int:
    return (math.ceil(math.log2(size)) if rounding else int(math.floor(math.log2(size)))) + 1 if size > 1 else 1


def _chunks(part: _Part) -> list[str] | None:
    """What each chunk of a part holds, in the offset table's order (``scanlines 0-15``, ``tile
    (2, 3)``, ``tile (0, 1) of level (1, 1)``); None when the header does not say enough."""
    if part.data_window is None or part.deep:
        return None
    x0, y0, x1, y1 = part.data_window
    width, height = x1 - x0 + 1, y1 - y0 + 1
    if width <= 0 or height <= 0:
        return None
    if part.tiles is None:
        lines = _LINES_PER_CHUNK.get(part.compression if part.compression is not None else -1)
        if lines is None or -(-height // lines) > _MAX_CHUNKS:
            return None
        return [f"scanlines {y}-{min(y1, y + lines - 1)}" for y in range(y0, y1 + 1, lines)]
    tx, ty, mode, rounding = part.tiles
    if tx <= 0 or ty <= 0 or mode not in _LEVEL_MODES:
        return None
    if mode == 0:
        levels = [((0, 0), width, height)]
    elif mode == 1:
        n = _level_count(max(width, height), rounding)
        levels = [
            ((k, k), w, h)
            for k, (w, h) in enumerate(zip(_level_sizes(width, n, rounding), _level_sizes(height, n, rounding)))
        ]
    else:
        ws = _level_sizes(width, _level_count(width, rounding), rounding)
        hs = _level_sizes(height, _level_count(height, rounding), rounding)
        levels = [((lx, ly), w, h) for ly, h in enumerate(hs) for lx, w in enumerate(ws)]
    if sum(-(-w // tx) * -(-h // ty) for _, w, h in levels) > _MAX_CHUNKS:
        return None
    return [
        f"tile ({col}, {row})" + ("" if level == (0, 0) else f" of level {level}")
        for level, w, h in levels
        for row in range(-(-h // ty))
        for col in range(-(-w // tx))
    ]


def chunk_problem(path: str) -> str | None:
    """What is wrong with where an EXR's chunks lie, in words, or None: every chunk of every
    part starts inside the file, after the offset tables, and the last chunk in the file ends
    inside it. Parts whose layout the header does not give (an unknown compression, deep data
    of a single-part file) and the parts after them are not checked; a header that cannot be
    parsed is OpenImageIO's to report."""
    try:
        size = os.path.getsize(path)
        with open(path, "rb") as handle:
            parts, multipart = _parts(handle)
            layouts = [_chunks(part) for part in parts]
            counts: list[int] = []
            for part, layout in zip(parts, layouts):
                count = part.chunk_count if part.chunk_count is not None else None if layout is None else len(layout)
                if count is None or not 0 <= count <= _MAX_CHUNKS:
                    break  # the tables after this one cannot be found
                counts.append(count)
            tables = [handle.read(8 * count) for count in counts]
            data_start = handle.tell()
            if any(len(table) < 8 * count for table, count in zip(tables, counts)):
                return f"the file is cut short ({size} bytes): it ends inside the table of where its chunks lie"
            last = (0, 0, 0)  # the chunk that starts last in the file: offset, part, index
            for p, (table, count) in enumerate(zip(tables, counts)):
                offsets = [_int(table, 8 * k, 8, False) for k in range(count)]
                outside = [k for k, offset in enumerate(offsets) if not data_start <= offset < size]
                if outside:
                    return _outside(size, parts, layouts, p, outside, offsets)
                last = max([last, *((offset, p, k) for k, offset in enumerate(offsets))])
            offset, p, k = last
            if not offset or parts[p].deep:
                return None
            handle.seek(offset)
            leader = 4 * multipart + (20 if parts[p].tiles is not None else 8)  # [part], y or tile, size
            head = handle.read(leader)
            end = offset + leader + (_int(head, leader - 4) if len(head) == leader else 0)
            if len(head) < leader or end > size:
                return f"the file is cut short ({size} bytes): {_what(parts, layouts, p, k)} would end at byte {end}"
    except (OSError, ValueError):
        return None
    return None


def _what(parts: list[_Part], layouts: list, p: int, k: int) -> str:
    layout = layouts[p]
    where = layout[k] if layout is not None and k < len(layout) else f"chunk {k}"
    return where + (f" of part {p}" if len(parts) > 1 else "")


def _outside(size: int, parts: list[_Part], layouts: list, p: int, outside: list[int], offsets: list[int]) -> str:
    first = _what(parts, layouts, p, outside[0])
    if offsets[outside[0]] == 0:
        return f"the file is incomplete: {len(outside)} of its {len(offsets)} chunks were never written (the first: {first})"
    return (
        f"the file is cut short ({size} bytes): {len(outside)} of its {len(offsets)} chunks lie past its end "
        f"(the first: {first}, at byte {offsets[outside[0]]})"
    )
