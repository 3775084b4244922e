"""Every EXR layout OpenImageIO reads, as T0, T1 or W, in both render paths and mixed freely:
scanline in either line order, tiles of any size (partial edge tiles), MIP- and rip-mapped files
(level 0 is the image), every compression, half / float / uint. Each output is checked against
numpy on the values stored in the inputs (read with OpenImageIO directly)."""

import shutil

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from bary_comp.io.probe import read_props
from bary_comp.io.tile_rows import TileRows
from bary_comp.lookdev.inspect import format_report, inspect_inputs
from bary_comp.settings import ExrCompression as EXR_COMPRESSIONS
from tests.exrfiles import DATA, blend, header, stored, write_exr
from tests.imagefiles import write_file
from tests.paths import PATHS, render_by

RIPMAP = DATA / "exr" / "ripmap.exr"  # 37x61 half RGB, tiles 16x24, by OpenEXR's exrmaketiled -r
WIDTH, HEIGHT = 37, 61

LAYOUTS = {
    "scanline": {},
    "decreasing": {"line_order": "decreasingY"},
    "tiles-64": {"tile": (64, 64)},  # one tile row holds the whole image
    "tiles-16x24": {"tile": (16, 24)},  # bands of 16 rows end inside tile rows
    "tiles-5x7": {"tile": (5, 7)},
    "mip": {"tile": (16, 16), "mip": True},
    "rip": None,  # the committed file
}
OTHERS = {"T0": "tiles-16x24", "T1": "decreasing", "W": "tiles-5x7"}


def make(path, layout, seed, **kw):
    if LAYOUTS[layout] is None:
        path.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(RIPMAP, path)
        return path
    pixels = np.random.default_rng(seed).random((HEIGHT, WIDTH, 3), dtype=np.float32) * 2
    return write_exr(path, pixels, **{**LAYOUTS[layout], **kw})


def inputs(tmp_path, layouts, **kw):
    return {
        label: make(tmp_path / label / f"{label.lower()}.1001.exr", layout, seed, **kw)
        for seed, (label, layout) in enumerate(layouts.items())
    }


def check(out, files, atol=1e-6):
    ref = blend(*(stored(files[k]) for k in ("T0", "T1", "W")))
    got = stored(out)
    assert got.shape == ref.shape
    np.testing.assert_allclose(got, ref, rtol=1e-6, atol=atol)


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("role", ["T0", "T1", "W"])
@pytest.mark.parametrize("layout", list(LAYOUTS))
def test_layout_in_any_role_and_path(tmp_path, monkeypatch, layout, role, path):
    files = inputs(tmp_path, {**OTHERS, role: layout})
    out = tmp_path / "out" / "c.####.exr"
    render_by(path, monkeypatch, *(f.parent for f in files.values()), out)
    check(tmp_path / "out" / "c.1001.exr", files)


def test_mip_files_hold_other_values_below_level_0(tmp_path):
    # So that reading a level other than 0 would show in the renders above (values < 2 there).
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(make(tmp_path / "m.exr", "mip", 3)))
    assert inp.seek_subimage(0, 1)
    level1 = inp.read_image(0, 1, 0, 3, oiio.FLOAT)
    inp.close()
    assert level1.shape == (HEIGHT // 2, WIDTH // 2, 3) and np.all(level1 == 7.0)


@pytest.mark.parametrize("compression", EXR_COMPRESSIONS)
@pytest.mark.parametrize("tiled", [False, True], ids=["scanline", "tiled"])
def test_every_compression(tmp_path, monkeypatch, compression, tiled):
    files = inputs(
        tmp_path,
        {"T0": "scanline", "T1": "scanline", "W": "scanline"},
        compression=compression,
        tile=(16, 24) if tiled else None,
    )
    render_by("bands", monkeypatch, *(f.parent for f in files.values()), tmp_path / "out" / "c.####.exr")
    check(tmp_path / "out" / "c.1001.exr", files)  # lossy codecs too: the reference is what they store


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("pixel_type", ["half", "float"])
def test_half_and_float_inputs_with_half_output(tmp_path, monkeypatch, pixel_type, path):
    files = inputs(tmp_path, {"T0": "tiles-16x24", "T1": "scanline", "W": "mip"}, pixel_type=pixel_type)
    render_by(path, monkeypatch, *(f.parent for f in files.values()), tmp_path / "out" / "c.####.exr", exr_type="half")
    ref = blend(*(stored(files[k]) for k in ("T0", "T1", "W")))
    np.testing.assert_allclose(stored(tmp_path / "out" / "c.1001.exr"), ref, rtol=2**-10, atol=2**-20)


@pytest.mark.parametrize("path", PATHS)
def test_uint_id_channels_keep_their_values(tmp_path, monkeypatch, path):
    rng = np.random.default_rng(5)
    files = {}
    for label in ("T0", "T1"):
        ids = rng.integers(0, 5000, size=(HEIGHT, WIDTH, 1)).astype(np.uint32)
        files[label] = write_exr(
            tmp_path / label / "id.1001.exr",
            ids,
            pixel_type="uint",
            channels=["id"],
            tile=(16, 24) if label == "T0" else None,
        )
    files["W"] = make(tmp_path / "W" / "w.1001.exr", "tiles-5x7", 9, channels=["R", "G", "B"])
    render_by(path, monkeypatch, *(f.parent for f in files.values()), tmp_path / "out" / "c.####.exr")
    ref = blend(*(stored(files[k]) for k in ("T0", "T1", "W")))
    assert stored(files["T0"]).max() > 1000  # stored as integers, not normalised
    np.testing.assert_allclose(stored(tmp_path / "out" / "c.1001.exr"), ref, rtol=1e-6)


def test_default_bands_over_tiles_that_do_not_divide_them(tmp_path):
    # 128-row bands (the default) over 96-row tiles, 300 rows: bands end inside tile rows.
    from bary_comp import render

    rng = np.random.default_rng(2)
    files = {
        label: write_exr(
            tmp_path / label / "x.1001.exr",
            rng.random((300, 70, 3), dtype=np.float32),
            tile=(64, 96) if label != "T1" else None,
        )
        for label in ("T0", "T1", "W")
    }
    render(*(str(f.parent) for f in files.values()), str(tmp_path / "o" / "c.####.exr"), exr_type="float")
    check(tmp_path / "o" / "c.1001.exr", files)


class _Recorder:
    """An ImageInput that records which tile rows each read_tiles call decodes."""

    def __init__(self, inp):
        self._inp, self.calls = inp, []

    def read_tiles(self, subimage, miplevel, xbegin, xend, ybegin, yend, *rest):
        self.calls.append((ybegin, yend))
        return self._inp.read_tiles(subimage, miplevel, xbegin, xend, ybegin, yend, *rest)

    @property
    def has_error(self):
        return self._inp.has_error


@pytest.mark.parametrize("origin_y", [0, -5, 13])
def test_each_tile_row_is_decoded_once_per_frame(tmp_path, origin_y):
    import OpenImageIO as oiio

    path = make(tmp_path / "t.exr", "tiles-16x24", 4, origin=(0, origin_y))
    part = read_props(str(path)).parts[0]
    inp = oiio.ImageInput.open(str(path))
    recorder = _Recorder(inp)
    rows = TileRows(recorder, part, 0, 3, oiio.FLOAT)
    got = np.concatenate([rows.rows(y, min(y + 16, origin_y + HEIGHT)) for y in range(origin_y, origin_y + HEIGHT, 16)])
    inp.close()
    np.testing.assert_array_equal(got, stored(path)[:, :, :3])
    decoded = [y for begin, end in recorder.calls for y in range(begin, end)]
    assert sorted(decoded) == list(range(origin_y, origin_y + HEIGHT))  # every row, once
    assert all((begin - origin_y) % 24 == 0 for begin, _ in recorder.calls)  # whole tile rows


def test_inspect_names_tiles_levels_and_line_order(tmp_path):
    files = {
        "T0": make(tmp_path / "a.exr", "tiles-16x24", 0),
        "T1": make(tmp_path / "b.exr", "mip", 1),
        "W": make(tmp_path / "c.exr", "decreasing", 2),
    }
    rip = make(tmp_path / "r.exr", "rip", 3)
    report = inspect_inputs(str(files["T0"]), str(files["T1"]), str(rip))
    text = format_report(report)
    assert "storage tiles 16x24, one level, line order increasingY" in text
    assert "storage tiles 16x16, mip-mapped (level 0 is read)" in text
    assert "storage tiles 16x24, rip-mapped (level 0 is read)" in text
    parts = report.to_dict()["inputs"]["T1"]["file"]["parts"]
    assert parts[0]["tiles"] == [16, 16] and parts[0]["levels"] == "mip-mapped"
    scan = inspect_inputs(str(files["W"]), str(files["W"]), str(files["W"]))
    assert "storage scanlines, line order decreasingY" in format_report(scan)
    assert scan.to_dict()["inputs"]["W"]["file"]["parts"][0]["tiles"] is None


def _damage_one_tile(path):
    """Overwrite bytes in the middle of the file (inside a tile's compressed data)."""
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 64] = b"\xff" * 64
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("damage", ["damaged", "truncated"])
def test_unreadable_tile_is_a_clear_error_with_no_output(tmp_path, monkeypatch, damage, path):
    rng = np.random.default_rng(8)
    for label in ("T0", "T1", "W"):
        for frame in (1001, 1002):
            write_exr(
                tmp_path / label / f"{label.lower()}.{frame}.exr",
                rng.random((HEIGHT, WIDTH, 3), dtype=np.float32),
                tile=(16, 16),
            )
    victim = tmp_path / "T1" / "t1.1002.exr"
    if damage == "damaged":
        _damage_one_tile(victim)
    else:
        victim.write_bytes(victim.read_bytes()[: len(victim.read_bytes()) * 2 // 3])
    args = [str(tmp_path / k) for k in ("T0", "T1", "W")] + ["-o", str(tmp_path / "out" / "c.####.exr"), "-j", "1"]
    if path == "whole":
        args += ["-w", "blur=sigma_px=0"]
    result = CliRunner().invoke(render_app, args)
    assert "Traceback" not in result.output
    assert "t1.1002.exr" in result.output and "frame 1002" in result.output
    if damage == "truncated":
        # Found from the offset table in the pre-flight (tests/io/test_exr_chunks.py): no frame is rendered.
        assert result.exit_code == 2 and "cut short" in result.output, result.output
        assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())
        return
    assert result.exit_code == 1, result.output
    # Frame 1001 is complete; nothing of frame 1002, not even a temporary file, is left.
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["c.1001.exr"]


def test_tiled_tiff_streams_like_tiled_exr(tmp_path, monkeypatch):
    # Any tiled part goes through the tile-row reader; float TIFF is scene-linear like EXR.
    files = inputs(tmp_path, {"T0": "scanline", "T1": "scanline", "W": "scanline"})
    pixels = np.random.default_rng(12).random((HEIGHT, WIDTH, 3), dtype=np.float32)
    tiff = tmp_path / "T1tif" / "t1.1001.tif"

    def tiles(spec):
        spec.tile_width = spec.tile_height = 16

    write_file(tiff, pixels, pixel_type="float", spec_edit=tiles)
    assert header(tiff).tile_width == 16
    render_by("bands", monkeypatch, files["T0"].parent, tiff.parent, files["W"].parent, tmp_path / "out" / "c.####.exr")
    ref = blend(stored(files["T0"]), stored(tiff), stored(files["W"]))
    np.testing.assert_allclose(stored(tmp_path / "out" / "c.1001.exr"), ref, rtol=1e-6, atol=1e-6)
