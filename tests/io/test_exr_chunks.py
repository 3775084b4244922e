"""An EXR cut short (a copy or a render that stopped) is found from its offset table when its
header is read, naming the chunk that lies past the end, not when its pixels are read. Files
written by OpenImageIO in every layout, then truncated."""

from __future__ import annotations

import math
import os
import shutil

import numpy as np
import pytest

from bary_comp.errors import InputError
from bary_comp.io.exr_header import chunk_problem
from bary_comp.io.probe import read_props
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.settings import ExrCompression
from tests.exrfiles import DATA, header, write_exr, write_parts

H, W = 61, 37
#: Scanlines per chunk of each compression (the OpenEXR file format's table).
LINES = {"none": 1, "rle": 1, "zips": 1, "zip": 16, "piz": 32, "pxr24": 16, "b44": 32, "b44a": 32}
LINES |= {"dwaa": 32, "dwab": 256}


def pixels(seed=0, shape=(H, W, 3)):
    return np.random.default_rng(seed).random(shape, dtype=np.float32)


def cut(path, keep: int):
    with open(path, "r+b") as handle:
        handle.truncate(keep)


def tile_count(path, tile):
    """Tiles of every MIP level, from the level sizes OpenImageIO reports."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    count, level = 0, 0
    while inp.seek_subimage(0, level):
        spec = inp.spec()
        count += math.ceil(spec.width / tile[0]) * math.ceil(spec.height / tile[1])
        level += 1
    inp.close()
    return count


def offsets(path, count):
    """Where the offset table of a one-part file lies and its ``count`` offsets: OpenEXR writes
    the first chunk right after the table, so the first offset is the table's end."""
    with open(path, "rb") as handle:
        data = handle.read()
    for at in range(8, len(data) - 8 * count):
        if int.from_bytes(data[at : at + 8], "little") == at + 8 * count:
            return at, [int.from_bytes(data[at + 8 * k : at + 8 * k + 8], "little") for k in range(count)]
    raise AssertionError("no offset table found")


@pytest.mark.parametrize("compression", [c.value for c in ExrCompression])
def test_every_chunk_of_an_intact_scanline_file_is_found_and_a_cut_one_is_named(tmp_path, compression):
    path = write_exr(tmp_path / "a.exr", pixels(), compression=compression)
    assert chunk_problem(str(path)) is None
    read_props(str(path))
    size = os.path.getsize(path)
    chunks = math.ceil(H / LINES[compression])
    cut(path, size - 3)  # inside the last chunk
    problem = chunk_problem(str(path))
    first = (chunks - 1) * LINES[compression]
    assert problem == f"the file is cut short ({size - 3} bytes): scanlines {first}-{H - 1} would end at byte {size}"
    with pytest.raises(InputError, match="cut short") as bad:
        read_props(str(path))
    assert bad.value.path == str(path) and bad.value.exit_code == 2


@pytest.mark.parametrize("tile, mip", [((16, 16), False), ((5, 7), False), ((16, 16), True), ((64, 64), True)])
def test_tiles_of_every_level_are_counted_and_a_missing_tile_is_named(tmp_path, tile, mip):
    path = write_exr(tmp_path / "t.exr", pixels(1), tile=tile, mip=mip)
    assert chunk_problem(str(path)) is None
    count = tile_count(path, tile)
    at, table = offsets(path, count)
    assert table == sorted(table) and table[0] == at + 8 * count
    cut(path, at + 8 * count)  # right after the table: every tile is missing
    assert chunk_problem(str(path)) == (
        f"the file is cut short ({at + 8 * count} bytes): {count} of its {count} chunks lie past its end "
        f"(the first: tile (0, 0), at byte {table[0]})"
    )


def test_a_tile_past_the_end_is_named_with_its_column_and_row(tmp_path):
    path = write_exr(tmp_path / "t.exr", pixels(2), tile=(8, 8))
    columns, rows = math.ceil(W / 8), math.ceil(H / 8)
    _, table = offsets(path, columns * rows)
    keep = table[-6] + 10  # inside the sixth tile from the end
    cut(path, keep)
    first = next(k for k, o in enumerate(table) if o >= keep)
    assert chunk_problem(str(path)) == (
        f"the file is cut short ({keep} bytes): {len(table) - first} of its {len(table)} chunks lie past its end "
        f"(the first: tile ({first % columns}, {first // columns}), at byte {table[first]})"
    )


def test_a_file_whose_chunks_were_never_written(tmp_path):
    # OpenEXR fills the offset table when the file is closed: a render that stopped leaves zeros.
    path = write_exr(tmp_path / "t.exr", pixels(3), tile=(16, 16))
    count = tile_count(path, (16, 16))
    at, _ = offsets(path, count)
    with open(path, "r+b") as handle:
        handle.seek(at)
        handle.write(bytes(8 * count))
    assert chunk_problem(str(path)) == (
        f"the file is incomplete: {count} of its {count} chunks were never written (the first: tile (0, 0))"
    )


def test_multipart_and_rip_mapped_files(tmp_path):
    parts = [(name, pixels(k, (20, 12, 3)), ["R", "G", "B"]) for k, name in enumerate(("a", "b"))]
    path = write_parts(tmp_path / "m.exr", parts)
    assert chunk_problem(str(path)) is None
    size = os.path.getsize(path)
    cut(path, size - 2)
    assert chunk_problem(str(path)) == (
        f"the file is cut short ({size - 2} bytes): scanlines 16-19 of part 1 would end at byte {size}"
    )
    rip = shutil.copy(DATA / "exr" / "ripmap.exr", tmp_path / "rip.exr")
    assert chunk_problem(str(rip)) is None
    size = os.path.getsize(rip)
    cut(rip, size - 1)
    # 37x61 in 16x24 tiles: 6 x 6 levels, the 1x1 one written last
    assert (
        chunk_problem(str(rip))
        == f"the file is cut short ({size - 1} bytes): tile (0, 0) of level (5, 5) would end at byte {size}"
    )


def test_the_blender_multilayer_file_is_intact():
    assert chunk_problem(str(DATA / "blender" / "multilayer.exr")) is None
    assert header(DATA / "blender" / "multilayer.exr").nchannels > 3


def test_the_pre_flight_names_the_file_and_the_frame_of_a_truncated_tile(tmp_path):
    for label in ("T0", "T1", "W"):
        for f in (1, 2, 3):
            write_exr(tmp_path / label / f"{label.lower()}.{f:04d}.exr", pixels(f), tile=(16, 16))
    bad = tmp_path / "W" / "w.0002.exr"
    cut(bad, os.path.getsize(bad) - 100)
    with pytest.raises(InputError) as info:
        make_plan(str(tmp_path / "T0"), str(tmp_path / "T1"), str(tmp_path / "W"), str(tmp_path / "o" / "c.####.exr"))
    assert info.value.path == str(bad) and info.value.frame == 2
    assert "cut short" in str(info.value) and "tile (" in str(info.value)
    assert not (tmp_path / "o").exists() or not os.listdir(tmp_path / "o")
    assert RenderOptions().missing == "error"  # the default: a bad frame is an error, not filled
