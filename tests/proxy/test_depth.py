"""Depth: the nearer object is in front wherever masks touch or overlap (depths from the
rasterised meshes), objects stand on the ground at their lowest outline row, a ground is the
plane y = 0 with normals up, and an overlap nothing orders is an error."""

import math

import numpy as np
import pytest

from bary_comp.errors import InputError, UsageError
from bary_comp.objects import parse_object_options
from bary_comp.proxy import ProxyOptions, build_proxy
from tests.proxy.helpers import disc, rasterise, rect, write_masks

H, W = 80, 120


def _depths(proxy):
    return {o.name: rasterise(proxy.camera, o.vertices, o.faces) for o in proxy.objects}


@pytest.mark.parametrize("order", [("front", "back"), ("back", "front")])
def test_the_nearer_is_in_front_where_masks_overlap(tmp_path, order):
    masks = {"front": disc(H, W, 50, 40, 22), "back": disc(H, W, 75, 36, 26)}
    proxy = build_proxy(write_masks(tmp_path / "m", masks), ProxyOptions(order=order))
    depth = _depths(proxy)
    near, far = order
    both = np.isfinite(depth[near]) & np.isfinite(depth[far])
    assert both.sum() > 200
    assert np.all(depth[near][both] < depth[far][both])
    assert any(f"{near!r} and {far!r} overlap" in n for n in proxy.notes)


def test_touching_masks_keep_their_order_along_the_seam(tmp_path):
    # Two flat-topped boxes side by side, the seam on a pixel edge: their grown regions overlap.
    masks = {"left": rect(H, W, 10, 10, 60, 70), "right": rect(H, W, 60, 20, 110, 70)}
    proxy = build_proxy(write_masks(tmp_path / "m", masks), ProxyOptions(order=("right", "left")))
    left, right = proxy.object("left"), proxy.object("right")
    seam = np.abs(left.image_points[:, 0] - 60) < 1e-9
    depth_left = proxy.camera.project(left.vertices[seam])[2]
    assert depth_left.min() > right.depth_m * 1.009  # left's outline behind right's, by the margin
    assert not proxy.notes  # they touch, they do not overlap


def test_grounds_are_flat_face_up_and_objects_stand_on_them(tmp_path):
    masks = {"vase": rect(H, W, 40, 20, 60, 61), "table": rect(H, W, -1, 50, W + 1, H + 1)}
    options = ProxyOptions(order=("vase", "table"), objects=parse_object_options(["table:shape=ground"]))
    proxy = build_proxy(write_masks(tmp_path / "m", masks), options)
    table, vase = proxy.object("table"), proxy.object("vase")
    assert np.allclose(table.vertices[:, 1], 0.0, atol=1e-12)
    assert np.allclose(table.normals, [0.0, 1.0, 0.0], atol=1e-9)
    assert table.depth_m is None and vase.standing
    lowest = np.argmax(vase.image_points[:, 1])
    assert math.isclose(vase.image_points[lowest, 1], 61.0, abs_tol=1e-9)
    assert abs(vase.vertices[lowest, 1]) < 1e-9 and abs(vase.origin[1]) < 1e-9
    # ... at the ground's depth at that row.
    assert math.isclose(vase.depth_m, float(proxy.camera.ground_depth(np.array([61.0]))[0]), rel_tol=1e-12)
    depth = _depths(proxy)
    both = np.isfinite(depth["vase"]) & np.isfinite(depth["table"])
    assert both.any() and np.all(depth["vase"][both] <= depth["table"][both] + 1e-9)


def test_an_object_off_the_ground_stays_at_the_reference_depth(tmp_path):
    masks = {"moon": disc(H, W, 30, 12, 8), "sea": rect(H, W, -1, 50, W + 1, H + 1)}
    options = ProxyOptions(objects=parse_object_options(["sea:shape=ground"]))
    proxy = build_proxy(write_masks(tmp_path / "m", masks), options)
    assert proxy.names == ("moon", "sea") and not proxy.object("moon").standing
    assert proxy.object("moon").depth_m == 4.0


def test_an_overlap_no_order_resolves_is_an_error(tmp_path):
    masks = {"a": disc(H, W, 50, 40, 20), "b": disc(H, W, 70, 40, 20)}
    folder = write_masks(tmp_path / "m", masks)
    with pytest.raises(
        InputError, match=r"'a' and 'b' overlap \(\d+ pixels\) and nothing says which is nearer.*--order"
    ):
        build_proxy(folder)
    with pytest.raises(UsageError, match="leaves out b"):
        build_proxy(folder, ProxyOptions(order=("a",)))
    with pytest.raises(UsageError, match="no object named 'c'"):
        build_proxy(folder, ProxyOptions(order=("a", "b", "c")))


def test_a_ground_above_the_horizon_is_an_error_that_names_the_tilt(tmp_path):
    masks = {"water": rect(H, W, -1, 5, W + 1, H + 1)}
    folder = write_masks(tmp_path / "m", masks)
    objects = parse_object_options(["water:shape=ground"])
    with pytest.raises(InputError, match=r"'water' is a ground.*row 5\.0.*horizon.*at least ([\d.]+) degrees") as info:
        build_proxy(folder, ProxyOptions(objects=objects, tilt_deg=5))
    need = float(info.value.message.split("at least ")[1].split(" ")[0])
    proxy = build_proxy(folder, ProxyOptions(objects=objects, tilt_deg=need + 0.01))
    assert proxy.camera.horizon_y < 4.0
    with pytest.raises(InputError, match="orthographic camera tilted 0 degrees sees no horizontal plane"):
        build_proxy(folder, ProxyOptions(objects=objects, tilt_deg=0, orthographic=True))
