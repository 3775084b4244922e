"""Independent references for the scene renders: cameras, rays, planes, Snell's law and a painting
sampled as Blender's Image Texture samples it, in numpy from the definitions.

The camera follows Blender's manual: it looks down its local -Z with +Y up; the sensor (and the
shift, and an orthographic camera's scale) spans the frame's width when the width is the larger
side (sensor fit Auto), and the pixel (c, r) of an image whose row 0 is the top has its centre at
``u = (c + 0.5) / W``, ``v = 1 - (r + 0.5) / H``. An Image Texture's texel centres are at
``(i + 0.5) / size``; Linear interpolation is bilinear between them, Extend clamps at the border.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def euler_xyz(rx: float, ry: float = 0.0, rz: float = 0.0) -> np.ndarray:
    """Blender's XYZ Euler rotation (radians) as a 3x3 matrix: Rz @ Ry @ Rx."""
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return z @ y @ x


@dataclass(frozen=True)
class Camera:
    location: tuple[float, float, float]
    rotation: tuple[float, float, float]  # XYZ Euler, radians
    width: int
    height: int
    lens_mm: float = 50.0
    sensor_mm: float = 36.0
    shift: tuple[float, float] = (0.0, 0.0)
    ortho_scale: float | None = None  # an orthographic camera's width (the larger side)

    @property
    def matrix(self) -> np.ndarray:
        return euler_xyz(*self.rotation)

    def _half_extent(self) -> tuple[float, float]:
        """Half the frame's width and height on the plane at distance 1 (or in units, ortho),
        and the larger side's full size, which the shift is measured in."""
        size = self.ortho_scale if self.ortho_scale is not None else self.sensor_mm / self.lens_mm
        aspect = self.width / self.height
        return (size / 2, size / 2 / aspect) if aspect >= 1 else (size / 2 * aspect, size / 2)

    def _fit_size(self) -> float:
        return self.ortho_scale if self.ortho_scale is not None else self.sensor_mm / self.lens_mm

    def pixel_uv(self) -> tuple[np.ndarray, np.ndarray]:
        c, r = np.meshgrid(np.arange(self.width), np.arange(self.height))
        return (c + 0.5) / self.width, 1.0 - (r + 0.5) / self.height

    def rays(self) -> tuple[np.ndarray, np.ndarray]:
        """Origins and unit directions (H x W x 3, world space) of the rays through pixel centres."""
        u, v = self.pixel_uv()
        hx, hy = self._half_extent()
        fit = self._fit_size()
        x = (2 * u - 1) * hx + self.shift[0] * fit
        y = (2 * v - 1) * hy + self.shift[1] * fit
        matrix, origin = self.matrix, np.asarray(self.location, float)
        if self.ortho_scale is not None:
            local = np.stack([x, y, np.zeros_like(x)], axis=-1)
            origins = origin + local @ matrix.T
            directions = np.broadcast_to(matrix @ np.array([0.0, 0.0, -1.0]), origins.shape).copy()
        else:
            local = np.stack([x, y, -np.ones_like(x)], axis=-1)
            directions = local @ matrix.T
            directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
            origins = np.broadcast_to(origin, directions.shape).copy()
        return origins, directions

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, v) of world points (... x 3) in this camera's frame."""
        local = (np.asarray(points, float) - np.asarray(self.location, float)) @ self.matrix
        hx, hy = self._half_extent()
        fit = self._fit_size()
        if self.ortho_scale is not None:
            x, y = local[..., 0], local[..., 1]
        else:
            x, y = local[..., 0] / -local[..., 2], local[..., 1] / -local[..., 2]
        return ((x - self.shift[0] * fit) / hx + 1) / 2, ((y - self.shift[1] * fit) / hy + 1) / 2


def sample(painting: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Bilinear samples of ``painting`` (H x W x C, row 0 the top) at (u, v), clamped at the border."""
    height, width = painting.shape[:2]
    x = np.clip(u * width - 0.5, 0, width - 1)
    y = np.clip((1 - v) * height - 0.5, 0, height - 1)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    x1, y1 = np.minimum(x0 + 1, width - 1), np.minimum(y0 + 1, height - 1)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    top = painting[y0, x0] * (1 - fx) + painting[y0, x1] * fx
    bottom = painting[y1, x0] * (1 - fx) + painting[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def hit_plane(origins, directions, point, normal):
    """Distance along each ray to the plane (inf where parallel or behind)."""
    normal = np.asarray(normal, float)
    denominator = directions @ normal
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((np.asarray(point, float) - origins) @ normal) / denominator
    return np.where((np.abs(denominator) > 1e-12) & (t > 1e-9), t, np.inf)


def reflect(directions, normal):
    normal = np.asarray(normal, float)
    return directions - 2 * (directions @ normal)[..., None] * normal


def refract(directions, normal, eta_ratio):
    """Snell's law: unit ``directions`` through a surface of unit ``normal`` (facing the incoming
    side), ``eta_ratio`` = n_incoming / n_outgoing; NaN where light is totally reflected."""
    normal = np.asarray(normal, float)
    cos_i = -(directions @ normal)
    sin2_t = eta_ratio**2 * (1 - cos_i**2)
    cos_t = np.sqrt(np.where(sin2_t <= 1, 1 - sin2_t, np.nan))
    return eta_ratio * directions + (eta_ratio * cos_i - cos_t)[..., None] * normal


def smooth_painting(width: int, height: int, period_px: float = 16.0) -> np.ndarray:
    """A painting of slow, distinct variations in each channel (linear values in [0.1, 0.9])."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    r = 0.5 + 0.4 * np.sin(2 * np.pi * x / period_px)
    g = 0.5 + 0.4 * np.sin(2 * np.pi * y / period_px)
    b = 0.1 + 0.8 * (x / width) * (1 - 0.5 * y / height)
    return np.stack([r, g, b], axis=-1).astype(np.float32)
