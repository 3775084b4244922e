"""The sRGB transfer function (IEC 61966-2-1), extended to all reals by odd symmetry.

Domain/range: float32 arrays of any shape; values outside [0, 1] (HDR, negatives) pass through
the extended curve, NaN stays NaN.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

_A = np.float32(0.055)
_GAMMA = np.float32(2.4)
_LIN_CUT = np.float32(0.0031308)
_ENC_CUT = np.float32(0.04045)


_STRIP = 1 << 16  # values per strip: the passes of a strip stay in the CPU cache


def _by_strips(kernel, values: np.ndarray) -> np.ndarray:
    x = np.ascontiguousarray(values, dtype=np.float32)
    flat = x.reshape(-1)
    out = np.empty_like(flat)
    with np.errstate(invalid="ignore"):
        for start in range(0, flat.size, _STRIP):
            kernel(flat[start : start + _STRIP], out[start : start + _STRIP])
    return out.reshape(np.shape(values))


def _decode(x: np.ndarray, out: np.ndarray) -> None:
    a = np.abs(x)
    np.add(a, _A, out=out)
    out *= np.float32(1 / 1.055)
    np.power(out, _GAMMA, out=out)
    np.copyto(out, a * np.float32(1 / 12.92), where=a <= _ENC_CUT)
    np.copysign(out, x, out=out)


def _encode(x: np.ndarray, out: np.ndarray) -> None:
    a = np.abs(x)
    np.power(a, np.float32(1 / 2.4), out=out)
    out *= np.float32(1.055)
    out -= _A
    np.copyto(out, a * np.float32(12.92), where=a <= _LIN_CUT)
    np.copysign(out, x, out=out)


def srgb_to_linear(encoded: np.ndarray) -> np.ndarray:
    """Decode sRGB-encoded values to linear light (a new float32 array of the same shape)."""
    return _by_strips(_decode, encoded)


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """Encode linear-light values with the sRGB curve (a new float32 array of the same shape)."""
    return _by_strips(_encode, linear)


@lru_cache(maxsize=4)
def decode_lut(bits: int, srgb: bool) -> np.ndarray:
    """float32 values of every ``bits``-bit code: normalised, and sRGB-decoded when ``srgb``."""
    codes = np.arange(2**bits, dtype=np.float64) / (2**bits - 1)
    values = srgb_to_linear(codes.astype(np.float32)) if srgb else codes.astype(np.float32)
    values.setflags(write=False)
    return values


def linear_to_srgb_uint8(linear: np.ndarray) -> np.ndarray:
    """Linear values to 8-bit sRGB codes (clips to [0, 1]; NaN gives 0), rounded to nearest.

    OpenCV's vectorised power and saturating casts do in four passes what a table lookup on
    16-bit indices does in twice the time.
    """
    import cv2

    x = np.fmax(linear, np.float32(0.0), dtype=np.float32)
    flat = x.reshape(x.shape[0], -1)
    curve = cv2.pow(flat, 1 / 2.4)
    codes = cv2.addWeighted(curve, 1.055 * 255, curve, 0.0, -0.055 * 255, dtype=cv2.CV_8U)
    # The toe by OpenCV's masked copy: numpy's copyto(where=) took as long as the rest together.
    toe = (flat <= _LIN_CUT).view(np.uint8)
    codes = cv2.copyTo(cv2.multiply(flat, 12.92 * 255, dtype=cv2.CV_8U), toe, codes)
    return codes.reshape(linear.shape)
