"""Every object's silhouette seen from the written camera is its mask: the meshes, projected with
the camera in numpy and rasterised at pixel centres, cover exactly the masks' pixels (binary
masks: no pixel differs; anti-aliased ones: only pixels next to the outline)."""

import numpy as np
import pytest

from bary_comp.objects import parse_object_options
from bary_comp.proxy import ProxyOptions, build_proxy
from tests.proxy.helpers import boundary_band, disc, expected_ids, grid, rasterise, rect, visible_ids, write_masks

H, W = 72, 120


def _scene():
    return {
        "ball": disc(H, W, 40, 38, 17),
        "post": rect(H, W, 70, 6, 79, 60),
        "pond": rect(H, W, -1, 44, W + 1, H + 1),
        "blob": np.clip(disc(H, W, 100, 20, 12) + rect(H, W, 95, 0, 105, 14), 0, 1),  # touches the top border
    }


@pytest.mark.parametrize(
    "tilt, fov, ortho",
    [(15, 40, False), (5, 70, False), (30, 25, False), (20, 40, True)],
)
def test_each_mesh_covers_exactly_its_region(tmp_path, tilt, fov, ortho):
    masks = _scene()
    folder = write_masks(tmp_path / "masks", masks)
    options = ProxyOptions(
        order=("ball", "post", "blob", "pond"),
        objects=parse_object_options(["pond:shape=ground", "post:shape=flat"]),
        tilt_deg=tilt,
        fov_deg=fov,
        orthographic=ortho,
        cell_px=4,
    )
    proxy = build_proxy(folder, options)
    for obj in proxy.objects:
        covered = np.isfinite(rasterise(proxy.camera, obj.vertices, obj.faces))
        assert np.array_equal(covered, obj.region), obj.name
        # The region is the mask, plus (completed) pixels of nearer masks only.
        nearer = np.zeros((H, W), bool)
        for other in proxy.names[: proxy.names.index(obj.name)]:
            nearer |= masks[other] > 0.5
        assert np.all(obj.region[~nearer] == (masks[obj.name] > 0.5)[~nearer]), obj.name


def test_the_visible_objects_are_the_masks_in_depth_order(tmp_path):
    masks = _scene()
    folder = write_masks(tmp_path / "masks", masks)
    options = ProxyOptions(order=("post", "ball", "blob", "pond"), objects=parse_object_options(["pond:shape=ground"]))
    proxy = build_proxy(folder, options)
    expected = expected_ids([masks[n] for n in proxy.names])
    assert np.array_equal(visible_ids(proxy), expected)


def test_anti_aliased_outlines_land_within_a_pixel(tmp_path):
    yy, xx = grid(H, W)
    soft = np.clip(20.5 - np.hypot(xx - 60, yy - 36), 0, 1).astype(np.float32)  # a 1 px ramp
    folder = write_masks(tmp_path / "masks", {"soft": soft})
    proxy = build_proxy(folder)
    covered = np.isfinite(rasterise(proxy.camera, proxy.objects[0].vertices, proxy.objects[0].faces))
    wrong = covered != (soft > 0.5)
    assert not (wrong & ~boundary_band(soft, 1)).any()
    # On a ramp of one value per pixel a pixel's distance from the outline is |value - 0.5|: only
    # pixels the outline's simplification (a quarter pixel) may pass differ.
    assert np.all(np.abs(soft[wrong] - 0.5) <= 0.25 + 1 / 255)
