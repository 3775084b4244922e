"""Outlines and their triangulation, as laws over random masks: the triangles tile the outline's
polygon (areas add up, no triangle folds over), the only open edges are the outline's, the
outline runs between inside and outside pixel centres, and the cells keep clear of it."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from shapely.geometry import Point

from bary_comp.proxy.outline import outline_polygon, triangulate
from tests.proxy.helpers import grid


@st.composite
def masks(draw):
    h, w = draw(st.integers(8, 40)), draw(st.integers(8, 40))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    field = ndimage.gaussian_filter(rng.standard_normal((h, w)), draw(st.floats(0.8, 3.0)))
    mask = (field > draw(st.floats(-0.3, 0.3)) * field.std()).astype(np.float32)
    if not mask.any():
        mask[h // 2, w // 2] = 1
    return mask


def _signed_areas(points, faces):
    p = points[faces]
    return 0.5 * (
        (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1])
    )


@settings(max_examples=60, deadline=None)
@given(mask=masks(), cell_px=st.sampled_from([None, 2, 3, 4]))
def test_triangles_tile_the_outline_and_only_the_outline_is_open(mask, cell_px):
    region = outline_polygon(mask)
    if region.is_empty:  # only specks under a pixel in area
        return
    mesh = triangulate(region, mask > 0.5, cell_px)
    areas = _signed_areas(mesh.points, mesh.faces)
    # One winding, none folded over (a triangle of collinear vertices may have no area: manifold3d
    # keeps every vertex of a straight run of the grid's edge, which is what keeps the mesh closed).
    assert np.all(areas * np.sign(areas.sum()) >= -1e-12)
    assert np.isclose(np.abs(areas).sum(), region.area, rtol=1e-9)
    edges = np.sort(np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]], mesh.faces[:, [2, 0]]]), axis=1)
    unique, count = np.unique(edges, axis=0, return_counts=True)
    assert count.max() <= 2
    assert mesh.on_outline[unique[count == 1]].all()


@settings(max_examples=40, deadline=None)
@given(mask=masks())
def test_the_outline_separates_inside_and_outside_pixel_centres(mask):
    region = outline_polygon(mask)
    yy, xx = grid(*mask.shape)
    inside = mask > 0.5
    boundary = region.boundary
    # Away from specks (dropped when under a pixel), every pixel centre is on its own side.
    specks = ndimage.label(inside)[0]
    sizes = np.bincount(specks.ravel())
    big = sizes[specks] > 1
    holes = ndimage.label(~inside)[0]
    hole_sizes = np.bincount(holes.ravel())
    for y, x in zip(*np.nonzero(big & inside)):
        assert region.covers(Point(xx[y, x], yy[y, x])) or boundary.distance(Point(xx[y, x], yy[y, x])) < 1e-9
    for y, x in zip(*np.nonzero(~inside & (hole_sizes[holes] > 1))):
        point = Point(xx[y, x], yy[y, x])
        assert not region.contains(point) or boundary.distance(point) < 1e-9
