"""Depths of the objects: where each stands, and the depth order where masks overlap.

Each object but a ground is a relief on a plane facing the camera at depth ``Z`` (its outline's
depth); its surface at pixel ``p`` is at camera depth ``Z * (1 - h(p) / focal_px)`` (perspective:
the relief's ``h`` pixels are ``h`` pixels wide at that depth) or ``Z - h(p) * pixel_m``
(orthographic). A ground's depth is fixed by its rows. Where two regions overlap (each grown by a
pixel, so their outlines count), the nearer object's surface must lie in front of the farther's
by ``MARGIN`` (one per cent of the depth, or of the reference depth in orthographic views) at
every pixel; against a ground, whose objects stand on it, only in front of it, over the regions
themselves. Those are bounds on ``Z``, linear in the other object's ``Z``: a backward pass, from
the farthest object, gives each its upper bound (grounds behind it are fixed), and a forward pass
from the nearest gives each the depth it wants (standing on a ground, else the reference depth)
pulled into ``[lower, upper]``. An object standing on a ground that the order moves is noted; a
lower bound above the upper bound means no depth satisfies the order (a chain of overlaps pinned
between grounds) and is an error naming the three objects.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bary_comp.errors import InputError
from bary_comp.proxy.camera import REFERENCE_DEPTH_M, Camera

MARGIN = 0.01


@dataclass
class Layer:
    """One object as the placement sees it."""

    name: str
    ground: bool
    region: np.ndarray  # H x W bool
    grown: np.ndarray  # H x W bool: the region grown by a pixel
    heights: np.ndarray | None  # relief heights in pixels over box, None for a ground
    box: tuple[int, int, int, int]  # y0, y1, x0, x1 of heights
    wanted: float = REFERENCE_DEPTH_M
    standing: bool = False

    def heights_in(self, y0: int, y1: int, x0: int, x1: int) -> np.ndarray:
        out = np.zeros((y1 - y0, x1 - x0), np.float64)
        if self.heights is None:
            return out
        by0, by1, bx0, bx1 = self.box
        iy0, iy1, ix0, ix1 = max(y0, by0), min(y1, by1), max(x0, bx0), min(x1, bx1)
        if iy1 > iy0 and ix1 > ix0:
            out[iy0 - y0 : iy1 - y0, ix0 - x0 : ix1 - x0] = self.heights[iy0 - by0 : iy1 - by0, ix0 - bx0 : ix1 - bx0]
        return out


def _box(mask: np.ndarray) -> tuple[int, int, int, int] | None:
    rows = np.flatnonzero(mask.any(axis=1))
    if not len(rows):
        return None
    cols = np.flatnonzero(mask.any(axis=0))
    return int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1


class _Overlap:
    """The pixels two layers share, with what the bounds need there."""

    def __init__(self, camera: Camera, near: Layer, far: Layer):
        # An object meets a ground where it stands: there the two may touch, so their regions
        # are not grown and no margin is kept.
        self.touch = near.ground or far.ground
        both = (near.region & far.region) if self.touch else (near.grown & far.grown)
        box = _box(both)
        self.empty = box is None
        if box is None:
            return
        y0, y1, x0, x1 = box
        where = both[y0:y1, x0:x1]
        self.camera = camera
        rows = np.broadcast_to((np.arange(y0, y1) + 0.5)[:, None], where.shape)[where]
        self.ground = camera.ground_depth(rows)
        self.near = self._coefficients(near.heights_in(y0, y1, x0, x1)[where])
        self.far = self._coefficients(far.heights_in(y0, y1, x0, x1)[where])

    def _coefficients(self, heights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(a, b) of the surface depth ``Z * a - b`` at each shared pixel."""
        if self.camera.orthographic:
            return np.ones_like(heights), heights * self.camera.pixel_m
        return 1.0 - heights / self.camera.focal_px, np.zeros_like(heights)

    def ahead(self, z: np.ndarray) -> np.ndarray:
        """The least depth behind a surface at depth ``z``."""
        if self.touch:
            return z
        return z + MARGIN * REFERENCE_DEPTH_M if self.camera.orthographic else z * (1.0 + MARGIN)

    def behind(self, z: np.ndarray) -> np.ndarray:
        """The largest depth in front of a surface at depth ``z``."""
        if self.touch:
            return z
        return z - MARGIN * REFERENCE_DEPTH_M if self.camera.orthographic else z / (1.0 + MARGIN)


def _surface(overlap: _Overlap, side: str, depth: float | None) -> np.ndarray:
    if depth is None:
        return overlap.ground
    a, b = overlap.near if side == "near" else overlap.far
    return depth * a - b


def place(layers: list[Layer], camera: Camera) -> tuple[dict[str, float], list[str]]:
    """The depth ``Z`` of every layer that is not a ground (``layers`` nearest first), and notes."""
    n = len(layers)
    overlaps: dict[tuple[int, int], _Overlap] = {}
    for i in range(n):
        for j in range(i + 1, n):
            if layers[i].ground and layers[j].ground:
                continue
            shared = _Overlap(camera, layers[i], layers[j])
            if not shared.empty:
                overlaps[i, j] = shared
    upper = [math.inf] * n
    upper_by: list[str | None] = [None] * n
    for i in reversed(range(n)):
        if layers[i].ground:
            continue
        for j in range(i + 1, n):
            overlap = overlaps.get((i, j))
            if overlap is None:
                continue
            if layers[j].ground:
                far = overlap.ground
            elif math.isfinite(upper[j]):
                far = _surface(overlap, "far", upper[j])
            else:
                continue
            a, b = overlap.near
            bound = float(np.min((overlap.behind(far) + b) / a))
            if bound < upper[i]:
                upper[i], upper_by[i] = bound, layers[j].name
    depth: dict[str, float] = {}
    notes: list[str] = []
    for i, layer in enumerate(layers):
        if layer.ground:
            continue
        lower, lower_by = -math.inf, None
        for j in range(i):
            overlap = overlaps.get((j, i))
            if overlap is None:
                continue
            near = _surface(overlap, "near", None if layers[j].ground else depth[layers[j].name])
            a, b = overlap.far
            bound = float(np.max((overlap.ahead(near) + b) / a))
            if bound > lower:
                lower, lower_by = bound, layers[j].name
        if lower > upper[i] * (1 + 1e-9) + 1e-12:
            raise InputError(
                f"no depth puts {layer.name!r} behind {lower_by!r} and in front of {upper_by[i]!r}, as the depth order "
                "and the ground need where their masks overlap; change the order (--order)"
            )
        z = max(lower, min(layer.wanted, upper[i]))
        if layer.standing and not math.isclose(z, layer.wanted, rel_tol=1e-9):
            why = f"behind {lower_by!r}" if z > layer.wanted else f"in front of {upper_by[i]!r}"
            notes.append(
                f"{layer.name!r} no longer stands on the ground: the depth order puts it {why}, "
                f"{z / layer.wanted:.3g} times as far as its base on the ground"
            )
        depth[layer.name] = z
    return depth, notes
