"""A disc inflates to a round cap: its normals face the camera at the centre and tilt towards the
outline as the chosen profile's analytic normals do; Poisson's solution over a disc is the
paraboloid (R^2 - r^2) / 4."""

import math

import numpy as np
import pytest

from bary_comp.objects import parse_object_options
from bary_comp.proxy import ProxyOptions, build_proxy
from bary_comp.proxy.relief import inflate, poisson_height
from tests.proxy.helpers import disc, grid, write_masks

H, W, R = 96, 128, 36.0
CX, CY = 64.0, 48.0


def _analytic_normal(x, y, relief, gamma):
    """The normal (camera space: right, up, towards the viewer) of h = relief (1 - r^2/R^2)^gamma."""
    r2 = (x - CX) ** 2 + (y - CY) ** 2
    q = 1.0 - r2 / R**2
    dh_dr2 = -relief * gamma * q ** (gamma - 1) / R**2
    dh_dx, dh_dy = dh_dr2 * 2 * (x - CX), dh_dr2 * 2 * (y - CY)
    n = np.stack([-dh_dx, dh_dy, np.ones_like(x)], axis=-1)  # image y points down
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def _camera_space(camera, vectors):
    right, up, forward = camera.basis()
    return np.stack([vectors @ right, vectors @ up, -(vectors @ forward)], axis=-1)


@pytest.mark.parametrize("round_", [1.0, 0.5, 0.0])
def test_a_disc_inflates_to_the_profiles_cap(tmp_path, round_):
    folder = write_masks(tmp_path / "m", {"disc": disc(H, W, CX, CY, R)})
    options = ProxyOptions(
        objects=parse_object_options([f"disc:relief_px={R}:round={round_}"]), orthographic=True, tilt_deg=0.0
    )
    proxy = build_proxy(folder, options)
    obj = proxy.objects[0]
    normals = _camera_space(proxy.camera, obj.normals)
    x, y = obj.image_points[:, 0], obj.image_points[:, 1]
    r = np.hypot(x - CX, y - CY)
    inner = r < 0.7 * R
    expected = _analytic_normal(x[inner], y[inner], R, 1.0 - round_ / 2)
    angle = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", normals[inner], expected), -1, 1)))
    assert angle.max() < 4.0, angle.max()
    centre = np.argmin(r)
    assert normals[centre, 2] > math.cos(math.radians(2))  # faces the camera
    # ... and tilts outwards, more the farther out.
    radial = ((normals[:, 0] * (x - CX) - normals[:, 1] * (y - CY)) / np.maximum(r, 1e-9))[inner]
    order = np.argsort(r[inner])
    assert np.all(radial[order][r[inner][order] > 3] > 0)
    tilt = np.degrees(np.arccos(normals[inner, 2]))
    assert np.corrcoef(r[inner], tilt)[0, 1] > 0.97
    # The cap's top is relief_px pixels towards the camera from the outline.
    depth = proxy.camera.project(obj.vertices)[2]
    assert math.isclose((depth.max() - depth.min()) / proxy.camera.pixel_m, R, rel_tol=0.03)


def test_perspective_cap_faces_the_camera_at_its_centre(tmp_path):
    folder = write_masks(tmp_path / "m", {"disc": disc(H, W, W / 2, H / 2, R)})
    proxy = build_proxy(folder, ProxyOptions(objects=parse_object_options([f"disc:relief_px={R}"])))
    obj = proxy.objects[0]
    centre = np.argmin(np.hypot(obj.image_points[:, 0] - W / 2, obj.image_points[:, 1] - H / 2))
    towards = proxy.camera.position - obj.vertices[centre]
    towards /= np.linalg.norm(towards)
    assert obj.normals[centre] @ towards > math.cos(math.radians(2))


def test_poisson_over_a_disc_is_the_paraboloid():
    yy, xx = grid(200, 200)
    for radius in (20.0, 90.0):  # one solved directly, one coarse to fine
        inside = (xx - 100) ** 2 + (yy - 100) ** 2 < radius**2
        f = poisson_height(inside)
        # The discrete problem is zero at the outside pixel centres, half a pixel beyond the outline.
        edge = radius + 0.5
        exact = np.where(inside, (edge**2 - (xx - 100) ** 2 - (yy - 100) ** 2) / 4, 0)
        assert np.abs(f - exact)[inside].max() < 0.025 * exact.max()


def test_inflate_is_zero_outside_and_peaks_at_relief():
    inside = disc(60, 60, 30, 30, 20) > 0.5
    h = inflate(inside, 12.0, 1.0)
    assert h.dtype == np.float32 and np.all(h[~inside] == 0) and math.isclose(float(h.max()), 12.0, rel_tol=1e-6)
    assert np.isfinite(h).all()


def test_a_narrow_stem_inflates_too(tmp_path):
    from tests.proxy.helpers import rect

    folder = write_masks(tmp_path / "m", {"stem": rect(H, W, 60, 10, 68, 90)})  # 8 px wide
    proxy = build_proxy(folder, ProxyOptions(orthographic=True, tilt_deg=0))
    obj = proxy.objects[0]
    height_px = (obj.vertices[:, 2] - obj.vertices[:, 2].min()) / proxy.camera.pixel_m  # +Z is towards the camera
    middle = (np.abs(obj.image_points[:, 0] - 64) < 1.01) & (np.abs(obj.image_points[:, 1] - 50) < 30)
    assert middle.sum() > 10
    # Its middle rises by most of its half-width, 3.5 px.
    assert height_px[middle].min() > 0.6 * 3.5
