"""Registration: in camera projection, every surface the camera sees directly emits the painting
at its own pixel, so T is the painting (seen through the pixel filter) whatever the geometry: a
checker's edges land where the painting has them, within 0.5 px, on the plane, the sphere, the
box, across their outlines and on the backdrop; perspective with shift, orthographic with shift,
and a portrait frame (the sensor fits the height)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.scene.inblender import cases

RUNS = {"perspective": "checker", "ortho": "checker", "portrait": "checker_portrait"}


def crossings(row: np.ndarray) -> list[float]:
    """Where a row of values crosses 0.5, in pixel coordinates (pixel c spans [c, c + 1])."""
    found = []
    for c in range(len(row) - 1):
        a, b = row[c], row[c + 1]
        if (a - 0.5) * (b - 0.5) < 0:
            found.append(c + 0.5 + (a - 0.5) / (a - b))
    return found


def edge_errors(image: np.ndarray, cell: tuple[int, int]) -> list[float]:
    """Distances of each crossing from the nearest checker edge, along rows and along columns,
    away from the corners (2 px) where both edges blur together."""
    errors = []
    for values, pitch, across in ((image, cell[0], cell[1]), (image.transpose(1, 0, 2), cell[1], cell[0])):
        for index, line in enumerate(values[..., 1]):
            if min(index % across, across - index % across) < 2:
                continue
            for x in crossings(line):
                errors.append(abs(x - round(x / pitch) * pitch))
    return errors


@pytest.mark.parametrize("run", RUNS)
def test_the_painting_lands_on_its_pixels(rendered, run):
    painting = cases.paintings()[RUNS[run]]
    got = rendered.image("registration", run, "T0", 1)
    assert got.shape == painting.shape
    cell = cases.REG_CELL if run != "portrait" else (cases.REG_CELL[1], cases.REG_CELL[0])
    errors = edge_errors(got, cell)
    edges = (painting.shape[1] // cell[0] - 1) * painting.shape[0] + (
        painting.shape[0] // cell[1] - 1
    ) * painting.shape[1]
    assert len(errors) > 0.6 * edges, "too few edges found"
    assert max(errors) < 0.5, f"{rendered.blender.name} {run}: an edge {max(errors):.2f} px off"
    # pixels whose centres are 2 px or more from an edge hold the painting's values (Cycles'
    # Blackman-Harris filter of width 1.5 px draws samples up to 1.5 px from a pixel's centre)
    assert np.abs(got - painting)[far_from_edges(painting.shape, cell, 2.0)].max() < 0.01


def far_from_edges(shape, cell, distance_px):
    y, x = np.mgrid[0 : shape[0], 0 : shape[1]] + 0.5
    return (np.minimum(x % cell[0], cell[0] - x % cell[0]) >= distance_px) & (
        np.minimum(y % cell[1], cell[1] - y % cell[1]) >= distance_px
    )


def test_a_transparent_backdrop_leaves_uncovered_pixels_clear(rendered):
    got = rendered.image("registration", "transparent", "T0", 1)
    assert got.shape[-1] == 4
    alpha = got[..., 3]
    assert alpha.min() == 0 and alpha.max() == 1
    covered = alpha == 1
    painting = cases.paintings()["checker"]
    far = far_from_edges(painting.shape, cases.REG_CELL, 1.0)
    assert np.abs(got[..., :3] - painting)[covered & far].max() < 0.01
    assert np.all(got[alpha == 0] == 0)


def test_instanced_objects_and_lights_are_set_up_too(rendered):
    """Objects and lights drawn through collection instances (outside the scene's own objects)
    emit the projected painting in T, their own emitting material and their area light gone (the
    ground's mirror would show the light)."""
    painting = cases.paintings()["sticky"]
    got = rendered.image("instanced", "T0", "T0", 1)
    tiles = np.zeros(got.shape[:2], bool)
    for cx, cy in ((-1, 0), (1, 0.5)):  # the tiles, 0.8 wide, seen from above at 16 px per unit
        c0, c1 = int(np.ceil((cx - 0.4 + 2) * 16)) + 1, int((cx + 0.4 + 2) * 16) - 1
        r0, r1 = int(np.ceil((2 - cy - 0.4) * 16)) + 1, int((2 - cy + 0.4) * 16) - 1
        tiles[r0:r1, c0:c1] = True
    assert np.abs(got - painting)[tiles].max() < 0.01  # the tiles emit the painting, not red
    assert got[..., 0].max() < 1.0  # nothing of the red emission (5.0) anywhere
