"""Texture images that filters read besides W (a paper scan): read once, checked, fitted."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .errors import FilterError

#: A tiled texture smaller than this on a side would repeat visibly at a glance.
MIN_TILE_PX = 16
#: A scaled texture may differ from the frame's aspect ratio by this fraction.
ASPECT_TOLERANCE = 0.01


@lru_cache(maxsize=4)
def _read_luma(path: str) -> np.ndarray:
    """The texture's Rec.709 luma of the stored values (float32 ``h x w``), read-only."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise FilterError(f"texture {path}: cannot be read ({oiio.geterror() or 'unknown format'})")
    try:
        spec = inp.spec()
        px = inp.read_image(0, 0, 0, min(spec.nchannels, 3), oiio.FLOAT)
        err = inp.geterror()
    finally:
        inp.close()
    if px is None or err:
        raise FilterError(f"texture {path}: cannot be read ({err or 'no pixels'})")
    px = np.asarray(px, dtype=np.float32).reshape(spec.height, spec.width, -1)
    if px.shape[2] >= 3:
        y = px[:, :, 0] * np.float32(0.2126) + px[:, :, 1] * np.float32(0.7152) + px[:, :, 2] * np.float32(0.0722)
    else:
        y = px[:, :, 0]
    if not np.isfinite(y).all():
        raise FilterError(f"texture {path}: holds NaN or Inf values")
    y = np.ascontiguousarray(y)
    y.flags.writeable = False
    return y


def check_fit(path: str, fit: str, width: int, height: int) -> None:
    """Raise FilterError naming ``path`` when the texture cannot be read or does not fit."""
    th, tw = _read_luma(path).shape
    if fit == "tile":
        if tw < MIN_TILE_PX or th < MIN_TILE_PX or tw > width or th > height:
            raise FilterError(
                f"texture {path}: is {tw} x {th} px; fit=tile repeats it from the top-left corner and "
                f"needs {MIN_TILE_PX} x {MIN_TILE_PX} px up to the frame's {width} x {height} px "
                "(use fit=scale for a larger scan)"
            )
    elif abs((tw / th) / (width / height) - 1.0) > ASPECT_TOLERANCE:
        raise FilterError(
            f"texture {path}: is {tw} x {th} px (aspect {tw / th:.3f}); fit=scale resizes it to the frame's "
            f"{width} x {height} px and needs the same aspect ratio ({width / height:.3f}, within 1%)"
        )


@lru_cache(maxsize=4)
def fitted_texture(path: str, fit: str, width: int, height: int) -> np.ndarray:
    """Zero-mean, unit-std ``height x width`` float32 texture (read-only): the luma of the file,
    tiled from the top-left corner (``fit=tile``) or resized to the frame (``fit=scale``, OpenCV
    area averaging down, bilinear up), then normalised (a flat texture stays 0)."""
    import cv2

    check_fit(path, fit, width, height)
    y = _read_luma(path)
    if fit == "tile":
        reps = (-(-height // y.shape[0]), -(-width // y.shape[1]))
        t = np.tile(y, reps)[:height, :width].astype(np.float32)
    else:
        down = y.shape[1] > width
        t = cv2.resize(y, (width, height), interpolation=cv2.INTER_AREA if down else cv2.INTER_LINEAR)
    t = t - np.float32(t.mean(dtype=np.float64))
    std = float(t.std(dtype=np.float64))
    t = np.ascontiguousarray(t / np.float32(std) if std > 1e-9 else t, dtype=np.float32)
    t.flags.writeable = False
    return t
