"""A preview of the relief: the proxy seen from its camera, shaded by its normals (PNG).

Each pixel shows the nearest object whose region covers it, lit by one distant light from the
upper left and in front (Lambert, with a little ambient light so that faces turned away still
show their shape); pixels no object covers are black. The surface is each object's own pixel
field (back-projected pixel centres at their depths), which is what the meshes sample.
"""

from __future__ import annotations

import os

import numpy as np

from bary_comp.io.png import encode_png
from bary_comp.io.tempfiles import write_atomic
from bary_comp.proxy.model import Proxy

LIGHT = np.array([-0.45, 0.6, 0.66])  # camera space: right, up, towards the viewer
AMBIENT = 0.12


def _camera_space(proxy: Proxy, vectors: np.ndarray) -> np.ndarray:
    right, up, forward = proxy.camera.basis()
    return np.stack([vectors @ right, vectors @ up, -(vectors @ forward)], axis=-1)


def shaded(proxy: Proxy) -> np.ndarray:
    """float32 H x W shading in [0, 1] from each object's pixel heights."""
    camera = proxy.camera
    out = np.zeros((camera.height_px, camera.width_px), np.float32)
    done = np.zeros(out.shape, bool)
    light = LIGHT / np.linalg.norm(LIGHT)
    for obj in proxy.objects:
        todo = obj.region & ~done
        if not todo.any():
            continue
        ys, xs = np.nonzero(todo)
        if obj.depth_m is None:
            normal = _camera_space(proxy, np.array([0.0, 1.0, 0.0]))
            out[ys, xs] = AMBIENT + (1 - AMBIENT) * max(float(normal @ light), 0.0)
        else:
            y0, _, x0, _ = obj.box
            gy, gx = np.gradient(obj.heights_px.astype(np.float64))
            # The relief rises towards the camera: in pixels, its normal is (-dh/dx, dh/dy, 1) in
            # camera space (image y points down), leaving out the tilt of off-axis rays.
            n = np.stack([-gx, gy, np.ones_like(gx)], axis=-1)
            n /= np.linalg.norm(n, axis=-1, keepdims=True)
            value = AMBIENT + (1 - AMBIENT) * np.clip(n @ light, 0.0, None)
            out[ys, xs] = value[ys - y0, xs - x0]
        done |= todo
    return out


def write_preview(proxy: Proxy, path: str | os.PathLike) -> None:
    """Write the shaded preview as an 8-bit sRGB PNG (the shading taken as display values)."""
    codes = np.round(np.clip(shaded(proxy), 0.0, 1.0) * 255).astype(np.uint8)
    write_atomic(os.fspath(path), encode_png(codes[:, :, None], srgb=True))
