"""Pixels of files whose data window is not the display window, placed by numpy here
(mutants of bary_comp/io/read.py that survived the rest of the suite: docs/testing.md)."""

import numpy as np
import pytest

from bary_comp.io.channels import select_channels
from bary_comp.io.probe import read_props
from bary_comp.io.read import RowReader, read_pixels
from tests.exrfiles import stored, write_exr
from tests.imagefiles import write_file


def _windows(data, display):
    def edit(spec):
        spec.x, spec.y = data[0], data[1]
        spec.full_x, spec.full_y, spec.full_width, spec.full_height = display

    return edit


@pytest.mark.parametrize("data_origin", [(13, 22), (8, 18), (16, 25)])
def test_data_window_is_placed_inside_an_offset_display_window(tmp_path, data_origin):
    display = (10, 20, 9, 7)  # x, y, width, height: not at the origin
    stored = np.random.default_rng(sum(data_origin)).random((4, 5, 3)).astype(np.float32) + 0.5
    path = write_file(tmp_path / "w.exr", stored, spec_edit=_windows(data_origin, display))
    props = read_props(str(path))
    got = read_pixels(str(path), select_channels(props, None, label="T0"), props.parts[0])
    want = np.zeros((7, 9, 3), np.float32)
    x, y = data_origin
    for row in range(4):
        for col in range(5):
            dy, dx = y + row - 20, x + col - 10
            if 0 <= dy < 7 and 0 <= dx < 9:
                want[dy, dx] = stored[row, col]
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("tile", [None, (4, 4)])
@pytest.mark.parametrize("band_rows", [3, 5])
def test_row_reader_bands_place_an_offset_data_window(tmp_path, tile, band_rows):
    # Data window right of and below the display window's corner, both away from the origin:
    # 3-row bands end exactly on the data window's top, 5-row bands straddle its top and bottom.
    display = (10, 20, 12, 14)
    values = np.random.default_rng(band_rows).random((8, 7, 3)).astype(np.float16) + 0.5
    path = write_exr(tmp_path / "w.exr", values, tile=tile, origin=(13, 23), display=display)
    props = read_props(str(path))
    reader = RowReader(str(path), select_channels(props, None, label="T0"), props.parts[0])
    try:
        bands = [reader.rows(y0, min(y0 + band_rows, 14)) for y0 in range(0, 14, band_rows)]
    finally:
        reader.close()
    want = stored(path)
    assert [band.shape for band in bands] == [(min(band_rows, 14 - y0), 12, 3) for y0 in range(0, 14, band_rows)]
    np.testing.assert_array_equal(np.concatenate(bands).astype(np.float64), want)
