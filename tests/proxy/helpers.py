"""Masks on disk and an independent look at a proxy: its meshes projected with the camera in
numpy and rasterised at pixel centres (coverage and depth), to compare with the masks."""

from __future__ import annotations

import os

import numpy as np

from bary_comp.io.png import encode_png


def write_mask(path: str, mask: np.ndarray) -> str:
    """An 8-bit grey PNG of a [0, 1] mask."""
    codes = np.round(np.clip(mask, 0, 1) * 255).astype(np.uint8)[:, :, None]
    with open(path, "wb") as handle:
        handle.write(encode_png(codes, srgb=False))
    return path


def write_masks(folder, masks: dict[str, np.ndarray]) -> str:
    os.makedirs(folder, exist_ok=True)
    for name, mask in masks.items():
        write_mask(os.path.join(folder, f"{name}.png"), mask)
    return str(folder)


def grid(height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel-centre coordinates (y, x)."""
    yy, xx = np.mgrid[:height, :width].astype(np.float64)
    return yy + 0.5, xx + 0.5


def disc(height: int, width: int, cx: float, cy: float, r: float) -> np.ndarray:
    yy, xx = grid(height, width)
    return ((xx - cx) ** 2 + (yy - cy) ** 2 < r * r).astype(np.float32)


def rect(height: int, width: int, x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    yy, xx = grid(height, width)
    return ((xx > x0) & (xx < x1) & (yy > y0) & (yy < y1)).astype(np.float32)


def rasterise(camera, vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Camera depth of the nearest triangle at each pixel centre (inf where none), from the world
    vertices projected with the camera (numpy, independent of how the mesh was built)."""
    x, y, z = camera.project(vertices)
    h, w = camera.height_px, camera.width_px
    depth = np.full((h, w), np.inf)
    for a, b, c in faces:
        xs, ys = x[[a, b, c]], y[[a, b, c]]
        i0, i1 = max(int(np.floor(ys.min() - 0.5)), 0), min(int(np.ceil(ys.max() - 0.5)) + 1, h)
        j0, j1 = max(int(np.floor(xs.min() - 0.5)), 0), min(int(np.ceil(xs.max() - 0.5)) + 1, w)
        if i1 <= i0 or j1 <= j0:
            continue
        py, px = np.mgrid[i0:i1, j0:j1] + 0.5
        d = (xs[1] - xs[0]) * (ys[2] - ys[0]) - (xs[2] - xs[0]) * (ys[1] - ys[0])
        if d == 0:
            continue
        l1 = ((px - xs[0]) * (ys[2] - ys[0]) - (xs[2] - xs[0]) * (py - ys[0])) / d
        l2 = ((xs[1] - xs[0]) * (py - ys[0]) - (px - xs[0]) * (ys[1] - ys[0])) / d
        l0 = 1 - l1 - l2
        inside = (l0 >= -1e-12) & (l1 >= -1e-12) & (l2 >= -1e-12)
        # Perspective-correct depth: 1/z is linear in the image.
        zz = l0 * z[a] + l1 * z[b] + l2 * z[c] if camera.orthographic else 1.0 / (l0 / z[a] + l1 / z[b] + l2 / z[c])
        window = depth[i0:i1, j0:j1]
        np.minimum(window, np.where(inside, zz, np.inf), out=window)
    return depth


def boundary_band(mask: np.ndarray, px: int = 1) -> np.ndarray:
    """Pixels within ``px`` pixels of the mask's outline (either side)."""
    from scipy import ndimage

    inside = mask > 0.5
    grown = ndimage.binary_dilation(inside, iterations=px)
    shrunk = ndimage.binary_erosion(inside, iterations=px, border_value=1)
    return grown & ~shrunk


def visible_ids(proxy) -> np.ndarray:
    """Index (in the proxy's order) of the nearest object at each pixel, -1 for none, from the
    rasterised meshes' depths."""
    depths = np.stack([rasterise(proxy.camera, o.vertices, o.faces) for o in proxy.objects])
    ids = np.argmin(depths, axis=0)
    ids[~np.isfinite(depths.min(axis=0))] = -1
    return ids


def expected_ids(masks: list[np.ndarray]) -> np.ndarray:
    """Index of the first (nearest) mask above 0.5 at each pixel, -1 for none."""
    out = np.full(masks[0].shape, -1)
    for k in reversed(range(len(masks))):
        out[masks[k] > 0.5] = k
    return out
