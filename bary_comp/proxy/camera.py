"""The camera a proxy is seen from, and the rays it casts through the masks' pixels.

World space is glTF's: metres, +Y up, the ground the plane ``y = 0``. The camera stands
``height_m`` above the ground at ``x = z = 0``, looks along -Z pitched down by ``tilt_deg`` (a
negative tilt looks up) and has no roll, so every image row is level. Image coordinates are the
masks' pixels: ``x`` to the right and ``y`` down from the top-left corner of the image, pixel
``(row i, column j)`` covering ``[j, j + 1] x [i, i + 1]`` with its centre at ``(j + 0.5, i + 0.5)``.

A point of the image at camera depth ``z`` (the distance along the optical axis) is
``origin(x, y) + z * direction(x, y)``: perspective rays start at the camera and their direction
has a forward component of 1; orthographic rays are parallel, one per point of the picture plane,
``pixel_m`` metres apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bary_comp.settings import DEFAULT_FOV_DEG, DEFAULT_TILT_DEG

#: The camera's height above the ground. Every picture is the same seen from any scale, so this
#: only sets the unit: the ground at the image's bottom row is a metre or two away.
CAMERA_HEIGHT_M = 1.0
#: Depth of objects that stand on nothing (no ground, or above the horizon), before the depth
#: order moves them; in orthographic views it also sets the size of a pixel.
REFERENCE_DEPTH_M = 4.0


@dataclass(frozen=True)
class Camera:
    """A level camera of the masks' resolution: vertical field of view, downward tilt."""

    width_px: int
    height_px: int
    fov_deg: float = DEFAULT_FOV_DEG
    tilt_deg: float = DEFAULT_TILT_DEG
    orthographic: bool = False
    height_m: float = CAMERA_HEIGHT_M
    #: Orthographic only: how far the camera stands back along its axis from the nominal position,
    #: so that every object is in front of it (set when the proxy is built).
    back_m: float = 0.0

    @property
    def focal_px(self) -> float:
        """The focal length in pixels: a point one metre ahead and ``s`` metres aside lands ``s * focal_px`` pixels off centre."""
        return 0.5 * self.height_px / math.tan(math.radians(self.fov_deg) / 2)

    @property
    def pixel_m(self) -> float:
        """Orthographic: the width of a pixel in metres (a perspective pixel's at the reference depth)."""
        return REFERENCE_DEPTH_M / self.focal_px

    @property
    def aspect(self) -> float:
        return self.width_px / self.height_px

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(right, up, forward) unit vectors in world space."""
        t = math.radians(self.tilt_deg)
        right = np.array([1.0, 0.0, 0.0])
        up = np.array([0.0, math.cos(t), -math.sin(t)])
        forward = np.array([0.0, -math.sin(t), -math.cos(t)])
        return right, up, forward

    @property
    def position(self) -> np.ndarray:
        """Where the camera node stands (orthographic: moved back by ``back_m``)."""
        _, _, forward = self.basis()
        return np.array([0.0, self.height_m, 0.0]) - self.back_m * forward

    def rays(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Origins and directions (``N x 3``) of the rays through image points, for depths
        measured from the nominal position (``back_m`` moves the camera, not the rays)."""
        x = np.asarray(x, np.float64).reshape(-1, 1)
        y = np.asarray(y, np.float64).reshape(-1, 1)
        right, up, forward = self.basis()
        eye = np.array([0.0, self.height_m, 0.0])
        dx = x - 0.5 * self.width_px
        dy = y - 0.5 * self.height_px
        if self.orthographic:
            s = self.pixel_m
            origins = eye + s * dx * right - s * dy * up
            return origins, np.broadcast_to(forward, origins.shape).copy()
        f = self.focal_px
        directions = forward + (dx / f) * right - (dy / f) * up
        return np.broadcast_to(eye, directions.shape).copy(), directions

    def points(self, x: np.ndarray, y: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """World points of image points at camera depths (``N x 3``)."""
        origins, directions = self.rays(x, y)
        return origins + np.asarray(depth, np.float64).reshape(-1, 1) * directions

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Image ``x``, ``y`` and camera depth of world points (the inverse of :meth:`points`)."""
        right, up, forward = self.basis()
        rel = np.asarray(points, np.float64) - np.array([0.0, self.height_m, 0.0])
        a, b, depth = rel @ right, rel @ up, rel @ forward
        if self.orthographic:
            s = self.pixel_m
            return 0.5 * self.width_px + a / s, 0.5 * self.height_px - b / s, depth
        f = self.focal_px
        return 0.5 * self.width_px + f * a / depth, 0.5 * self.height_px - f * b / depth, depth

    @property
    def horizon_y(self) -> float:
        """The image row of the horizon: the ground is seen below it. Orthographic views looking
        down see the ground on every row (``-inf``); level or upward ones on none (``inf``)."""
        t = math.radians(self.tilt_deg)
        if self.orthographic:
            return -math.inf if self.tilt_deg > 0 else math.inf
        return 0.5 * self.height_px - self.focal_px * math.tan(t)

    def ground_depth(self, y: np.ndarray) -> np.ndarray:
        """Camera depth at which the rays of image row ``y`` meet the ground (NaN where they do
        not: at and above the horizon). The same for every column: the camera has no roll."""
        y = np.asarray(y, np.float64)
        origins, directions = self.rays(np.full(y.size, 0.5 * self.width_px), y.ravel())
        with np.errstate(divide="ignore", invalid="ignore"):
            depth = -origins[:, 1] / directions[:, 1]
        depth[~(directions[:, 1] < 0)] = np.nan
        return depth.reshape(y.shape)

    def tilt_for_horizon_above(self, y: float) -> float:
        """The smallest downward tilt (degrees) whose horizon is above image row ``y``."""
        return math.degrees(math.atan((0.5 * self.height_px - y) / self.focal_px))
