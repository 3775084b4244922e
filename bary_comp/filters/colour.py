"""Colour helpers: sRGB transfer function, working-space moves, Oklab/OkLCh and HSV operations.

Everything here is vectorised numpy, works on any real values (the transfer functions are
extended odd-symmetrically below 0 and continue their curve above 1) and lets NaN through
without warnings when called under ``np.errstate(all="ignore")`` (as filters are).
"""

from __future__ import annotations

from functools import lru_cache, partial

import numpy as np

from bary_comp.colour.transfer import linear_to_srgb, srgb_to_linear
from bary_comp.rowwise import rowwise

from .base import FrameContext
from .errors import FilterError

# Oklab (Björn Ottosson, 2020): XYZ (D65) -> LMS, and LMS^(1/3) -> Lab.
_XYZ_TO_LMS = np.array(
    [
        [0.8189330101, 0.3618667424, -0.1288597137],
        [0.0329845436, 0.9293118715, 0.0361456387],
        [0.0482003018, 0.2643662691, 0.6338517070],
    ]
)
_LMS_TO_LAB = np.array(
    [
        [0.2104542553, 0.7936177850, -0.0040720468],
        [1.9779984951, -2.4285922050, 0.4505937099],
        [0.0259040371, 0.7827717662, -0.8086757660],
    ]
)

#: Rec.709 luma weights, applied to display-encoded values (Y').
LUMA_709 = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)


# One sRGB implementation for the whole project: the pipeline's.
srgb_encode = linear_to_srgb
srgb_decode = srgb_to_linear


def is_display(ctx: FrameContext) -> bool:
    if ctx.blend_space == "display":
        return True
    if ctx.blend_space == "linear":
        return False
    raise FilterError(f"blend_space must be 'linear' or 'display', got {ctx.blend_space!r}")


def to_display(w: np.ndarray, ctx: FrameContext) -> np.ndarray:
    """W in display encoding (encodes when the blend space is linear)."""
    return w if is_display(ctx) else srgb_encode(w)


def from_display(d: np.ndarray, ctx: FrameContext) -> np.ndarray:
    """Back from display encoding to the blend space."""
    return d if is_display(ctx) else srgb_decode(d)


def to_linear(w: np.ndarray, ctx: FrameContext) -> np.ndarray:
    """W in linear light (decodes when the blend space is display)."""
    return srgb_decode(w) if is_display(ctx) else w


def from_linear(x: np.ndarray, ctx: FrameContext) -> np.ndarray:
    return srgb_encode(x) if is_display(ctx) else x


def luma(d: np.ndarray) -> np.ndarray:
    """Rec.709 luma ``H x W`` of a display-encoded ``H x W x C`` image (C = 1: the channel).

    Three products and two sums, each rounded once in float32 (``(r kr + g kg) + b kb``): the
    same bits at every CPU level and wherever the pixel sits in a band. A BLAS matrix-vector
    product gives the same values in its vector loop but rounds its tail otherwise.
    """
    if d.shape[-1] == 1:
        return d[..., 0]
    out = np.multiply(d[..., 0], LUMA_709[0])
    out += d[..., 1] * LUMA_709[1]
    out += d[..., 2] * LUMA_709[2]
    return out


@lru_cache(maxsize=16)
def _rgb_lms(key: bytes) -> tuple[np.ndarray, np.ndarray]:
    m = np.frombuffer(key, dtype=np.float64).reshape(3, 3)
    rgb_to_lms = _XYZ_TO_LMS @ m
    # Normalise so that the working white RGB (1, 1, 1) lands exactly on LMS (1, 1, 1), i.e. on
    # the Oklab achromatic axis: greys then stay exactly grey whatever the primaries.
    rgb_to_lms = rgb_to_lms / (rgb_to_lms @ np.ones(3))[:, None]
    return rgb_to_lms, np.linalg.inv(rgb_to_lms)


def _matrix_key(rgb_to_xyz: np.ndarray) -> bytes:
    m = np.asarray(rgb_to_xyz, dtype=np.float64)
    if m.shape != (3, 3) or not np.all(np.isfinite(m)) or abs(np.linalg.det(m)) < 1e-12:
        raise FilterError(f"rgb_to_xyz must be an invertible finite 3x3 matrix, got {m!r}")
    return m.tobytes()


def linear_to_oklab(rgb: np.ndarray, rgb_to_xyz: np.ndarray) -> np.ndarray:
    """Linear RGB ``... x 3`` (primaries given by ``rgb_to_xyz``) -> Oklab ``... x 3`` (float64)."""
    to_lms, _ = _rgb_lms(_matrix_key(rgb_to_xyz))
    return np.cbrt(np.asarray(rgb, np.float64) @ to_lms.T) @ _LMS_TO_LAB.T


def oklab_to_linear(lab: np.ndarray, rgb_to_xyz: np.ndarray) -> np.ndarray:
    _, from_lms = _rgb_lms(_matrix_key(rgb_to_xyz))
    lms = np.asarray(lab, np.float64) @ np.linalg.inv(_LMS_TO_LAB).T
    return (lms * lms * lms) @ from_lms.T


def oklab_ab_transform(rgb: np.ndarray, rgb_to_xyz: np.ndarray, ab: np.ndarray) -> np.ndarray:
    """Apply the 2x2 matrix ``ab`` to the (a, b) plane of Oklab, keeping L; linear RGB in/out.

    A rotation by theta is an OkLCh hue shift at constant lightness and chroma; a scale is a
    chroma (saturation) change. Done as one linear map between the cube-root LMS stages, in
    float32 through OpenCV's vectorised 3x3 transforms (several times faster than float64
    matrix products, and far inside the precision a weight needs), row by row at one vector
    phase (``bary_comp.rowwise``): OpenCV rounds the last pixels of an array otherwise than
    the others, so a band would differ from the whole frame in its last pixel.
    """
    to_lms, from_lms = _rgb_lms(_matrix_key(rgb_to_xyz))
    op = np.eye(3)
    op[1:, 1:] = ab
    mid = np.linalg.inv(_LMS_TO_LAB) @ op @ _LMS_TO_LAB
    matrices = tuple(m.astype(np.float32) for m in (to_lms, mid, from_lms))
    pixels = np.asarray(rgb, dtype=np.float32)
    rows = pixels if pixels.ndim == 3 else pixels.reshape(1, -1, 3)
    return rowwise(partial(_oklab_ab_pixels, matrices), rows).reshape(pixels.shape)


def _oklab_ab_pixels(matrices: tuple[np.ndarray, ...], pixels: np.ndarray) -> np.ndarray:
    import cv2

    to_lms, mid, from_lms = matrices
    lms = np.cbrt(cv2.transform(pixels, to_lms))
    lms = cv2.transform(lms, mid)
    cube = np.multiply(lms, lms)
    cube *= lms
    out = cv2.transform(cube, from_lms)
    # Greys lie on the achromatic axis, which the transform keeps; float32 rounding would move
    # them by a few 1e-7, so exact greys are copied through as they are.
    flat = pixels.reshape(-1, 3)
    grey = flat[:, 0] == flat[:, 1]
    grey &= flat[:, 1] == flat[:, 2]
    return cv2.copyTo(pixels, grey.view(np.uint8).reshape(-1, 1), out)


def hsv_hue_shift(d: np.ndarray, shift_deg: float) -> np.ndarray:
    """Rotate the HSV hue of display-encoded RGB by ``shift_deg``, keeping value and chroma.

    Written as ``max``/``max - min`` (value and chroma) so that it is defined for any real RGB,
    and equal to the usual HSV round trip for RGB in [0, 1].
    """
    r, g, b = d[..., 0], d[..., 1], d[..., 2]
    v = np.maximum(np.maximum(r, g), b)
    c = v - np.minimum(np.minimum(r, g), b)
    safe = np.where(c > 0, c, np.float32(1))
    h = np.where(
        v == r,
        np.mod((g - b) / safe, 6),
        np.where(v == g, (b - r) / safe + 2, (r - g) / safe + 4),
    )
    h = np.mod(h + np.float32(shift_deg / 60.0), 6).astype(np.float32)
    out = np.empty_like(d)
    for i, n in enumerate((5.0, 3.0, 1.0)):
        k = np.mod(np.float32(n) + h, 6)
        out[..., i] = v - c * np.clip(np.minimum(k, 4 - k), 0, 1)
    # Keep exact greys (and non-finite pixels) as they were.
    return np.where((c > 0)[..., None], out, d).astype(np.float32, copy=False)


def hsv_saturation(d: np.ndarray, factor: float) -> np.ndarray:
    """Scale HSV saturation at constant value: ``v - (v - rgb) * factor`` (v = max channel)."""
    v = np.max(d, axis=-1, keepdims=True)
    return (v - (v - d) * np.float32(factor)).astype(np.float32, copy=False)
