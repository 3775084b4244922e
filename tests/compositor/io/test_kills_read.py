"""Pixels of files whose data window is not the display window, placed by numpy here
(mutants of compositor/io/read.py that survived the rest of the suite: docs/testing.md)."""

import numpy as np
import pytest

from compositor.io.channels import select_channels
from compositor.io.probe import read_props
from compositor.io.read import read_pixels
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
