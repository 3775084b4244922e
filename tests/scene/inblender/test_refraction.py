"""A glass slab (transmission 1, eta 1.5, 3 units thick) over a wall emitting the projected
painting: through the slab the painting shows shifted by Snell's law, each camera ray bent at
the top face and bent back at the bottom face, against the path traced in numpy."""

from __future__ import annotations

import numpy as np

from tests.scene.inblender import cases
from tests.scene.inblender import geometry as geo

TOLERANCE = 0.005


def reference(painting: np.ndarray):
    camera = cases.SLAB_CAMERA
    origins, directions = camera.rays()
    direct = geo.sample(painting, *camera.pixel_uv())
    up = (0.0, 0.0, 1.0)
    top = origins + geo.hit_plane(origins, directions, (0, 0, cases.SLAB_TOP), up)[..., None] * directions
    inside = geo.refract(directions, up, 1.0 / cases.SLAB_IOR)
    bottom = top + ((cases.SLAB_BOTTOM - top[..., 2]) / inside[..., 2])[..., None] * inside
    out = geo.refract(inside, up, cases.SLAB_IOR)
    wall = bottom + (-bottom[..., 2] / out[..., 2])[..., None] * out
    through = top[..., 0] < 0
    value = np.where(through[..., None], geo.sample(painting, *camera.project(wall)), direct)
    # 1.5 px either side of the slab's edge, and rays that leave through its side, are not compared
    pixel = (camera.sensor_mm / camera.lens_mm) * (camera.location[2] - cases.SLAB_TOP) / camera.width
    clear = (np.abs(top[..., 0]) > 1.5 * pixel) & ~(through & (bottom[..., 0] > 0))
    return value, clear, through, direct


def test_a_glass_slab_shifts_the_painting_by_snells_law(rendered):
    painting = cases.paintings()["slab"]
    expected, clear, through, direct = reference(painting)
    got = rendered.image("slab", "glass", "T0", 1)
    error = np.abs(got - expected)[clear]
    assert error.max() < TOLERANCE, f"{rendered.blender.name}: max error {error.max():.4f}"
    # through the slab the painting is not where it would be without it
    assert np.abs(got - direct)[clear & through].max() > 0.2
    assert np.abs(got - direct)[clear & ~through].max() < TOLERANCE
