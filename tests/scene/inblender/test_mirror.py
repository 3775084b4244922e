"""A mirror floor reflecting a projected painting, against the reflection traced in numpy: the
camera ray hits the floor, the mirrored ray hits the wall, and the wall there emits the painting
at that point's projection into the camera. With k_s = 0.6 the floor is 0.4 x the painting at its
pixel + 0.6 x that reflection; with Fresnel, Fresnel's term of eta = 1.33 replaces 0.6."""

from __future__ import annotations

import numpy as np
import pytest

from tests.scene.inblender import cases
from tests.scene.inblender import geometry as geo

TOLERANCE = 0.005  # half floats (5e-4 at 1) and samples 0.005 px off the pixel's centre


def fresnel(cos_i: np.ndarray, ior: float) -> np.ndarray:
    """Fresnel's reflectance of a dielectric for unpolarised light (the Fresnel node's)."""
    c = np.abs(cos_i)
    g2 = ior * ior - 1 + c * c
    g = np.sqrt(np.maximum(g2, 0))
    a = (g - c) / (g + c)
    b = (c * (g + c) - 1) / (c * (g - c) + 1)
    return np.where(g2 > 0, 0.5 * a * a * (1 + b * b), 1.0)


def _on_wall(points):
    return (np.abs(points[..., 0]) <= 10) & (points[..., 2] >= 0) & (points[..., 2] <= 10)


def reference(painting: np.ndarray, reflection=None, ior=None):
    """The T pass of the mirror scene per pixel centre, and the pixels whose neighbours are all
    of the same kind (wall, floor) for comparison."""
    camera = cases.MIRROR_CAMERA
    origins, directions = camera.rays()
    direct = geo.sample(painting, *camera.pixel_uv())
    wall_point, wall_normal = (0, cases.MIRROR_WALL_Y, 0), (0, -1, 0)
    t_wall = geo.hit_plane(origins, directions, wall_point, wall_normal)
    t_floor = geo.hit_plane(origins, directions, (0, 0, 0), (0, 0, 1))
    on_wall = (t_wall < t_floor) & _on_wall(origins + np.where(np.isfinite(t_wall), t_wall, 0)[..., None] * directions)
    floor = origins + np.where(np.isfinite(t_floor), t_floor, 0)[..., None] * directions
    mirrored = geo.reflect(directions, (0, 0, 1))
    t_back = geo.hit_plane(floor, mirrored, wall_point, wall_normal)
    back = floor + np.where(np.isfinite(t_back), t_back, 0)[..., None] * mirrored
    seen = geo.sample(painting, *camera.project(back)) * (np.isfinite(t_back) & _on_wall(back))[..., None]
    weight = fresnel(directions[..., 2], ior)[..., None] if ior is not None else reflection
    value = np.where(on_wall[..., None], direct, (1 - weight) * direct + weight * seen)
    kind = on_wall.astype(int)
    same = np.ones_like(on_wall)
    for axis in (0, 1):
        for step in (1, -1):
            same &= np.roll(kind, step, axis=axis) == kind
    same[[0, -1], :] = same[:, [0, -1]] = True
    return value, same


def test_a_mirror_floor_reflects_the_projected_painting(rendered):
    painting = cases.paintings()["mirror"]
    expected, compare = reference(painting, reflection=0.6)
    got = rendered.image("mirror", "constant", "T0", 1)
    assert got.shape == expected.shape
    error = np.abs(got - expected)[compare]
    assert error.max() < TOLERANCE, f"{rendered.blender.name}: max error {error.max():.4f}"
    # the reference is not the painting: the floor's pixels hold the reflection
    floor = ~np.all(np.isclose(expected, geo.sample(painting, *cases.MIRROR_CAMERA.pixel_uv())), axis=-1)
    assert floor.sum() > 1000 and np.abs(got - geo.sample(painting, *cases.MIRROR_CAMERA.pixel_uv()))[floor].max() > 0.1


def test_each_painting_pass_projects_its_own_painting(rendered):
    painting = cases.paintings()["mirror_t1"]
    expected, compare = reference(painting, reflection=0.6)
    got = rendered.image("mirror", "constant", "T1", 1)
    assert np.abs(got - expected)[compare].max() < TOLERANCE


@pytest.mark.parametrize("ior", [1.33])
def test_fresnel_weighs_the_mirror_by_fresnels_term(rendered, ior):
    expected, compare = reference(cases.paintings()["mirror"], ior=ior)
    got = rendered.image("mirror", "fresnel", "T0", 1)
    error = np.abs(got - expected)[compare]
    assert error.max() < TOLERANCE, f"{rendered.blender.name}: max error {error.max():.4f}"


def test_a_mirror_reflects_the_backdrop_at_infinity(rendered):
    """Where no proxy is, the painting is a backdrop at infinity in the camera's space: camera
    rays see it at their pixel, the floor's mirrored rays where their direction projects, which
    for a level camera is the pixel mirrored about the horizon."""
    painting = cases.paintings()["mirror"]
    u, v = cases.SKY_CAMERA.pixel_uv()
    got = rendered.image("mirror", "sky", "T0", 1)
    middle = got.shape[0] // 2
    sky, floor = slice(0, middle - 1), slice(middle + 1, None)
    assert np.abs(got[sky] - geo.sample(painting, u, v)[sky]).max() < TOLERANCE
    assert np.abs(got[floor] - geo.sample(painting, u, 1 - v)[floor]).max() < TOLERANCE
