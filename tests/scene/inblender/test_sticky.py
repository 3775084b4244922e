"""Sticky projection: the texture goes with the object. A card moves 8 px between frames 1 and 2
and a sheet stretches 1.5 times along x (a shape key); projected from the camera at frame 1, the
card's pixels at frame 2 are its pixels at frame 1 moved 8 px, and the sheet's are frame 1's
stretched about its centre. Camera projection instead leaves the painting in place."""

from __future__ import annotations

import numpy as np

from tests.scene.inblender import cases
from tests.scene.inblender import geometry as geo

PX_PER_UNIT = 16  # 64 px over an orthographic width of 4


def _region(centre, size):
    """Pixel rows and columns strictly inside a rectangle (world x, y) of the top-down view."""
    (cx, cy), (sx, sy) = centre, size
    c0, c1 = (cx - sx / 2 + 2) * PX_PER_UNIT + 2, (cx + sx / 2 + 2) * PX_PER_UNIT - 2
    r0, r1 = (2 - (cy + sy / 2)) * PX_PER_UNIT + 2, (2 - (cy - sy / 2)) * PX_PER_UNIT - 2
    return slice(int(np.ceil(r0)), int(r1)), slice(int(np.ceil(c0)), int(c1))


def test_the_first_frame_shows_the_painting(rendered):
    painting = cases.paintings()["sticky"]
    first = rendered.image("sticky", "sticky", "T0", 1)
    assert np.abs(first - painting).max() < 0.01


def test_a_moving_object_carries_its_texture(rendered):
    first, second = (rendered.image("sticky", "sticky", "T0", f) for f in (1, 2))
    rows, cols = _region((-0.1, 0.9), (1.6, 1.0))  # the card at frame 2
    moved = slice(cols.start - cases.STICKY_MOVE_PX, cols.stop - cases.STICKY_MOVE_PX)
    assert np.abs(second[rows, cols] - first[rows, moved]).max() < 0.01
    painting = cases.paintings()["sticky"]
    assert np.abs(second[rows, cols] - painting[rows, cols]).max() > 0.2  # it did move


def test_a_deforming_object_carries_its_texture(rendered):
    first, second = (rendered.image("sticky", "sticky", "T0", f) for f in (1, 2))
    rows, cols = _region((0.0, -0.9), (1.5 * cases.STICKY_STRETCH, 1.0))
    centre = 32.0  # the sheet's centre, x = 0, in pixels
    x = np.arange(cols.start, cols.stop) + 0.5
    source = centre + (x - centre) / cases.STICKY_STRETCH  # where each pixel's texel was at frame 1
    u = source / 64
    v = 1 - (np.arange(rows.start, rows.stop) + 0.5) / 64
    expected = geo.sample(first, *np.meshgrid(u, v))
    assert np.abs(second[rows, cols] - expected).max() < 0.03


def test_camera_projection_leaves_the_painting_in_place(rendered):
    painting = cases.paintings()["sticky"]
    second = rendered.image("sticky", "camera", "T0", 2)
    assert np.abs(second - painting).max() < 0.01
