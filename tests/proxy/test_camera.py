"""The proxy camera: rays and projection are inverses, the horizon and the ground plane agree
with the geometry of a tilted pinhole, measured from first principles."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from bary_comp.proxy.camera import Camera


@settings(max_examples=60, deadline=None)
@given(
    tilt=st.floats(-60, 60),
    fov=st.floats(10, 120),
    ortho=st.booleans(),
    x=st.floats(0, 320),
    y=st.floats(0, 180),
    depth=st.floats(0.2, 50),
)
def test_project_inverts_points(tilt, fov, ortho, x, y, depth):
    camera = Camera(320, 180, fov, tilt, ortho)
    px, py, pz = camera.project(camera.points(np.array([x]), np.array([y]), np.array([depth])))
    assert abs(px[0] - x) < 1e-6 and abs(py[0] - y) < 1e-6 and abs(pz[0] - depth) < 1e-9


def test_the_image_centre_looks_along_the_tilt():
    camera = Camera(200, 100, 40, 15)
    point = camera.points(np.array([100.0]), np.array([50.0]), np.array([1.0]))[0]
    assert math.isclose(math.degrees(math.atan2(1.0 - point[1], -point[2])), 15.0, abs_tol=1e-9)


def test_the_top_row_is_half_the_field_of_view_above_the_axis():
    camera = Camera(200, 100, 40, 0)
    top = camera.points(np.array([100.0]), np.array([0.0]), np.array([1.0]))[0]
    assert math.isclose(math.degrees(math.atan2(top[1] - 1.0, -top[2])), 20.0, abs_tol=1e-9)


def test_ground_depth_lands_on_the_ground_below_the_horizon_only():
    camera = Camera(400, 300, 40, 15)
    horizon = camera.horizon_y
    # The horizon row's ray is level: tan(tilt) focal lengths above the centre.
    assert math.isclose(horizon, 150 - camera.focal_px * math.tan(math.radians(15)))
    rows = np.array([horizon - 1, horizon + 0.5, 200.0, 299.5])
    depth = camera.ground_depth(rows)
    assert np.isnan(depth[0])
    points = camera.points(np.full(3, 17.0), rows[1:], depth[1:])
    assert np.allclose(points[:, 1], 0.0, atol=1e-9)
    assert np.all(np.diff(depth[1:]) < 0)  # lower rows are nearer


def test_an_orthographic_camera_looking_down_sees_the_ground_on_every_row():
    camera = Camera(100, 80, 40, 20, orthographic=True)
    assert camera.horizon_y == -math.inf
    depth = camera.ground_depth(np.array([0.5, 79.5]))
    points = camera.points(np.array([3.0, 3.0]), np.array([0.5, 79.5]), depth)
    assert np.allclose(points[:, 1], 0.0, atol=1e-12)
    assert np.isnan(Camera(100, 80, 40, 0, orthographic=True).ground_depth(np.array([40.0]))).all()
