"""The sRGB transfer function (IEC 61966-2-1), extended to all reals by odd symmetry.

Domain/range: float32 arrays of any shape; values outside [0, 1] (HDR, negatives) pass through
the extended curve, NaN stays NaN.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from bary_comp.rowwise import rowwise

_A = np.float32(0.055)
_GAMMA = np.float32(2.4)
_LIN_CUT = np.float32(0.0031308)
_ENC_CUT = np.float32(0.04045)


def _decode(x: np.ndarray) -> np.ndarray:
    a = np.abs(x)
    out = np.add(a, _A)
    out *= np.float32(1 / 1.055)
    np.power(out, _GAMMA, out=out)
    np.copyto(out, a * np.float32(1 / 12.92), where=a <= _ENC_CUT)
    return np.copysign(out, x, out=out)


def _encode(x: np.ndarray) -> np.ndarray:
    a = np.abs(x)
    out = np.power(a, np.float32(1 / 2.4))
    out *= np.float32(1.055)
    out -= _A
    np.copyto(out, a * np.float32(12.92), where=a <= _LIN_CUT)
    return np.copysign(out, x, out=out)


def _float32_rowwise(kernel, values: np.ndarray) -> np.ndarray:
    # The power's value for a pixel must not depend on the rows of the call (bands, strips):
    # bary_comp.rowwise lays the rows out at one vector phase.
    with np.errstate(invalid="ignore"):
        return rowwise(kernel, np.asarray(values, dtype=np.float32))


def srgb_to_linear(encoded: np.ndarray) -> np.ndarray:
    """Decode sRGB-encoded values to linear light (a new float32 array of the same shape)."""
    return _float32_rowwise(_decode, encoded)


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """Encode linear-light values with the sRGB curve (a new float32 array of the same shape)."""
    return _float32_rowwise(_encode, linear)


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
    16-bit indices does in twice the time; run row by row at one vector phase
    (``bary_comp.rowwise``), so that a band's codes are the whole frame's.
    """
    return rowwise(_srgb_codes, np.asarray(linear, dtype=np.float32), dtype=np.uint8)


def _srgb_codes(linear: np.ndarray) -> np.ndarray:
    import cv2

    flat = np.fmax(linear, np.float32(0.0), dtype=np.float32).reshape(1, -1)
    curve = cv2.pow(flat, 1 / 2.4)
    codes = cv2.addWeighted(curve, 1.055 * 255, curve, 0.0, -0.055 * 255, dtype=cv2.CV_8U)
    # The toe by OpenCV's masked copy: numpy's copyto(where=) took as long as the rest together.
    toe = (flat <= _LIN_CUT).view(np.uint8)
    return cv2.copyTo(cv2.multiply(flat, 12.92 * 255, dtype=cv2.CV_8U), toe, codes)
