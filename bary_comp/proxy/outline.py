"""A region's outline and its triangulation in image coordinates.

The outline is the 0.5 iso-line of the mask (``skimage.measure.find_contours``, which
interpolates between pixel centres), so a binary mask's outline passes half-way between inside and
outside pixel centres and an anti-aliased one where its edge crosses 0.5. It is simplified by at
most ``SIMPLIFY_PX`` (less than the 0.35 px that separates a pixel centre from the outline at a
diagonal step), so the pixels a silhouette covers are the mask's own.

The triangulation of a relief: square cells of ``cell_px`` pixels, on one grid for the whole image, fill the
region's interior (two triangles a cell), and manifold3d's triangulator (through trimesh) fills the
band between those cells and the outline. The band's inner rings carry every grid node along them,
so cells and band share vertices and the mesh has no cracks; its only open edges are the outline.
Where cells of ``cell_px`` cover less than half the region (a narrow stem), they are halved, down
to a pixel, so every relief wider than about six pixels has vertices inside it.
A plane (a flat object, a ground) needs no vertex inside: the region's polygon alone is
triangulated. manifold3d's triangulator keeps every vertex it is given; earcut drops collinear
ones, which would leave T-junctions (cracks) along the grid's edges.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage
from shapely.geometry import MultiPolygon, Polygon, box
from skimage.measure import find_contours
from trimesh.creation import triangulate_polygon

from bary_comp.proxy.masks import INSIDE

SIMPLIFY_PX = 0.25
#: Islands and holes of the outline smaller than this are dropped (a stray pixel's outline is a
#: diamond of half a pixel).
MIN_AREA_PX = 1.0
#: Cells are halved (down to a pixel) until they cover this share of a relief's region.
MIN_COVER = 0.5
#: Grid cells keep this far (in pixels) from the outline, so the band between them is never empty.
CELL_MARGIN_PX = 0.75


@dataclass(frozen=True)
class Mesh2D:
    """A triangulated region: vertices in image coordinates, faces, which vertices are on the outline."""

    points: np.ndarray  # N x 2 float64 (x, y)
    faces: np.ndarray  # M x 3 int64
    on_outline: np.ndarray  # N bool


def bounding_box(inside: np.ndarray, pad: int = 1) -> tuple[int, int, int, int]:
    """(y0, y1, x0, x1) of the True pixels of ``inside``, grown by ``pad`` within the image."""
    rows = np.flatnonzero(inside.any(axis=1))
    cols = np.flatnonzero(inside.any(axis=0))
    h, w = inside.shape
    return (
        max(int(rows[0]) - pad, 0),
        min(int(rows[-1]) + 1 + pad, h),
        max(int(cols[0]) - pad, 0),
        min(int(cols[-1]) + 1 + pad, w),
    )


def outline_polygon(values: np.ndarray) -> MultiPolygon:
    """The region where ``values`` (float H x W) is above 0.5, as polygons in image coordinates."""
    inside = values > INSIDE
    if not inside.any():
        return MultiPolygon()
    y0, y1, x0, x1 = bounding_box(inside)
    # Outside the image counts as outside: the outline of a region at the border runs along it.
    crop = np.pad(values[y0:y1, x0:x1].astype(np.float64), 1)
    # A value of exactly 0.5 is outside ("above 0.5"); nudged so the iso-line keeps clear of it.
    crop[crop == INSIDE] = INSIDE - 1e-6
    outers: list[np.ndarray] = []
    holes: list[np.ndarray] = []
    for contour in find_contours(crop, INSIDE, positive_orientation="high"):
        ring = np.column_stack([contour[:, 1] + (x0 - 0.5), contour[:, 0] + (y0 - 0.5)])
        if len(ring) < 4:
            continue
        area = 0.5 * float(np.sum(ring[:-1, 0] * ring[1:, 1] - ring[1:, 0] * ring[:-1, 1]))
        if abs(area) < MIN_AREA_PX:
            continue
        # With y down, the islands of high values find_contours winds positively have area < 0.
        (outers if area < 0 else holes).append(ring)
    shells = sorted((Polygon(r) for r in outers), key=lambda p: p.area)
    owned: list[list[np.ndarray]] = [[] for _ in shells]
    for hole in holes:
        x, y = hole[0]
        for i, shell in enumerate(shells):  # the smallest island around the hole owns it
            if shell.area > Polygon(hole).area and shapely.contains_xy(shell, x, y):
                owned[i].append(hole)
                break
    polygons = [Polygon(s.exterior.coords, owned[i]) for i, s in enumerate(shells)]
    region = shapely.make_valid(MultiPolygon(polygons)) if polygons else MultiPolygon()
    region = region.simplify(SIMPLIFY_PX, preserve_topology=True)
    return _as_multipolygon(region)


def _as_multipolygon(geometry) -> MultiPolygon:
    if isinstance(geometry, MultiPolygon):
        return geometry
    if isinstance(geometry, Polygon):
        return MultiPolygon([geometry]) if not geometry.is_empty else MultiPolygon()
    parts = [g for g in getattr(geometry, "geoms", []) if isinstance(g, Polygon | MultiPolygon)]
    out: list[Polygon] = []
    for part in parts:
        out.extend(part.geoms if isinstance(part, MultiPolygon) else [part])
    return MultiPolygon([p for p in out if not p.is_empty])


#: Pixel offsets nearer than 1 + sqrt(1/2) + CELL_MARGIN_PX = 2.46 px: a pixel centre is that far
#: from every outside pixel centre when all of these neighbours are inside.
_CLEAR = np.array([[dx * dx + dy * dy < 6.04 for dx in range(-2, 3)] for dy in range(-2, 3)])


def interior_cells(inside: np.ndarray, cell_px: int) -> tuple[np.ndarray, int, int]:
    """Which ``cell_px`` cells of the image's grid lie inside the region, ``CELL_MARGIN_PX`` clear
    of its outline: (bool per cell over the region's box, first cell row, first cell column).
    The outline lies at most a pixel before the nearest outside pixel centre (outside the image
    counts as outside), and a cell's corner is 0.71 px from its nearest pixel centre."""
    y0, y1, x0, x1 = bounding_box(inside, pad=0)
    r0, c0 = y0 // cell_px, x0 // cell_px
    rows, cols = -(-y1 // cell_px) - r0, -(-x1 // cell_px) - c0
    crop = np.zeros((rows * cell_px + 4, cols * cell_px + 4), bool)
    ys, xs = r0 * cell_px, c0 * cell_px
    ye, xe = min(ys + rows * cell_px, inside.shape[0]), min(xs + cols * cell_px, inside.shape[1])
    crop[2 : 2 + ye - ys, 2 : 2 + xe - xs] = inside[ys:ye, xs:xe]
    clear = ndimage.binary_erosion(crop, structure=_CLEAR)[2:-2, 2:-2]
    cells = clear.reshape(rows, cell_px, cols, cell_px).all(axis=(1, 3))
    return cells, r0, c0


def _cells_polygon(cells: np.ndarray, cell_px: int, r0: int, c0: int):
    """The union of the cells, from one box per horizontal run of cells."""
    boxes = []
    for row in range(cells.shape[0]):
        line = np.concatenate([[False], cells[row], [False]])
        edges = np.flatnonzero(line[1:] != line[:-1])
        for start, stop in zip(edges[::2] + c0, edges[1::2] + c0):
            y = (row + r0) * cell_px
            boxes.append(box(start * cell_px, y, stop * cell_px, y + cell_px))
    return shapely.union_all(boxes) if boxes else None


def triangulate(region: MultiPolygon, inside: np.ndarray, cell_px: int | None) -> Mesh2D:
    """Triangles covering ``region`` exactly: grid cells inside, a constrained triangulation of the
    band around them; with ``cell_px`` None (a plane needs no vertices inside) the region alone."""
    node_points = np.zeros((0, 2))
    node_faces = np.zeros((0, 3), np.int64)
    band = region
    ci = cj = np.zeros(0, np.int64)
    if cell_px is not None:
        # A narrow region gets finer cells, so that its relief has vertices inside to stand on.
        while True:
            cells, r0, c0 = interior_cells(inside, cell_px)
            if cell_px == 1 or cells.sum() * cell_px**2 >= MIN_COVER * inside.sum():
                break
            cell_px = max(1, cell_px // 2)
        ci, cj = np.nonzero(cells)
        ci, cj = ci + r0, cj + c0
    if cell_px is not None and len(ci):
        # Grid nodes and two triangles a cell; node (r, c) at (c * cell_px, r * cell_px).
        ncols = int(cj.max()) + 2
        corners = np.stack([ci * ncols + cj, ci * ncols + cj + 1, (ci + 1) * ncols + cj + 1, (ci + 1) * ncols + cj], 1)
        used, index = np.unique(corners, return_inverse=True)
        index = index.reshape(corners.shape)
        node_points = np.column_stack([(used % ncols) * cell_px, (used // ncols) * cell_px]).astype(np.float64)
        node_faces = np.concatenate([index[:, [0, 1, 2]], index[:, [0, 2, 3]]])
        grid = shapely.segmentize(_cells_polygon(cells, cell_px, r0, c0), cell_px)
        band = _as_multipolygon(region.difference(grid))
    rings = [np.asarray(ring.coords) for poly in region.geoms for ring in (poly.exterior, *poly.interiors)]
    outline = np.concatenate(rings) @ np.array([1.0, 1.0j])  # exact coordinates, as complex numbers
    pieces_points = [node_points]
    pieces_faces = [node_faces]
    offset = len(node_points)
    for polygon in band.geoms:
        if polygon.area <= 0:
            continue
        vertices, faces = triangulate_polygon(polygon, engine="manifold")
        vertices = np.asarray(vertices, np.float64)
        # Vertices of the band's inner rings are grid nodes; segmentize put them there to within
        # rounding, and merging needs them exact.
        if cell_px is not None:
            snapped = np.round(vertices / cell_px) * cell_px
            exact = np.all(np.abs(snapped - vertices) < 1e-6, axis=1)
            vertices[exact] = snapped[exact]
        pieces_points.append(vertices)
        pieces_faces.append(np.asarray(faces, np.int64) + offset)
        offset += len(vertices)
    points = np.concatenate(pieces_points)
    faces = np.concatenate(pieces_faces)
    keys, inverse = np.unique(points @ np.array([1.0, 1.0j]), return_inverse=True)  # merged by exact position
    points = np.column_stack([keys.real, keys.imag])
    faces = inverse.ravel()[faces]
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    on_outline = np.isin(keys, outline)
    return Mesh2D(points, faces, on_outline)
