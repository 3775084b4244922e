"""The one place where pixel dtypes are converted.

Policy (as in scikit-image): the middle of bary-comp works on float32 ``H x W x C`` arrays.
- float32 stays float32; float16 (EXR half) and float64 are converted to float32 by value.
  Files stored as half are read and written as half, converted here (IEEE round to nearest
  even, overflow to infinity: exactly numpy's casts, through OpenCV's vector instructions).
- Unsigned integers that encode a [0, 1] signal (8- and 16-bit PNG/TIFF/JPEG/DPX) map their
  full code range onto [0, 1]: ``value / (2**bits - 1)``.
- 32-bit unsigned integer channels (ID passes) keep their integer values, never normalised.
- Going back to integers is the one step that clips: to [0, 2**bits - 1] after rounding
  (10 and 12 bits held in uint16, see ``to_uint``).
Nothing else rescales or clips values; HDR values above 1 pass through float paths untouched.
The one fused exception is ``colour.transfer.linear_to_srgb_uint8``, which encodes and quantises
8-bit sRGB outputs in one step under the same rounding and clipping rule.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from bary_comp.rowwise import rowwise

_INT_MAX = {np.dtype(np.uint8): 255.0, np.dtype(np.uint16): 65535.0}


def to_float32(array: np.ndarray) -> np.ndarray:
    """Return ``array`` as float32 under the policy above (no copy when already float32)."""
    dtype = array.dtype
    if dtype == np.float32:
        return array
    if dtype in _INT_MAX:
        out = array.astype(np.float32)
        out *= np.float32(1.0 / _INT_MAX[dtype])
        return out
    if dtype == np.float16:
        return _half_cast(array, np.float32)
    if dtype.kind == "f" or dtype == np.uint32:
        return array.astype(np.float32)
    raise TypeError(f"unsupported pixel dtype {dtype}")


def to_half(array: np.ndarray) -> np.ndarray:
    """float32 values as float16 (EXR half), rounded to nearest even; beyond 65504 is infinite."""
    if array.dtype != np.float32:
        raise TypeError(f"to_half takes float32, got {array.dtype}")
    # Row by row at one vector phase (bary_comp.rowwise): OpenCV converts an array's last
    # values in a scalar tail, so a band's halves must not depend on where the band ends.
    return rowwise(_to_half_pixels, array, dtype=np.float16)


def _to_half_pixels(pixels: np.ndarray) -> np.ndarray:
    import cv2

    # multiplying by one is exact
    return cv2.multiply(pixels.reshape(1, -1), 1.0, dtype=cv2.CV_16F)


def _half_cast(array: np.ndarray, dtype) -> np.ndarray:
    """Halves to float32: exact, so any loop of OpenCV's gives the same values."""
    import cv2

    if array.size == 0:
        return array.astype(dtype)
    # OpenCV converts a 2-D view of any channel count; multiplying by one is exact.
    flat = np.ascontiguousarray(array).reshape(array.shape[0], -1) if array.ndim > 1 else array.reshape(1, -1)
    return cv2.multiply(flat, 1.0, dtype=cv2.CV_32F).reshape(array.shape)


def to_uint(array: np.ndarray, bits: int) -> np.ndarray:
    """Quantise a float array in [0, 1] to ``bits`` (8, 10, 12 or 16) unsigned integer codes.

    Rounds to nearest (ties to even) and clips to the code range; NaN becomes 0. 8-bit codes
    are uint8, the others uint16. 10- and 12-bit codes (DPX) are held as writers take them, in
    the top bits of 16 with their own top bits repeated below: OpenImageIO's DPX writer keeps
    the top bits (it truncates), so it stores the nearest code, and the 16-bit value is that
    code's nearest 16-bit value.
    """
    if bits not in (8, 10, 12, 16):
        raise ValueError(f"bits must be 8, 10, 12 or 16, got {bits}")
    # Row by row at one vector phase (bary_comp.rowwise), as to_half.
    out = rowwise(partial(_codes, bits), np.asarray(array), dtype=np.uint8 if bits == 8 else np.uint16)
    if bits in (10, 12):
        out = np.minimum(out, np.uint16(2**bits - 1))
        out = (out << np.uint16(16 - bits)) | (out >> np.uint16(2 * bits - 16))
    return out


def _codes(bits: int, pixels: np.ndarray) -> np.ndarray:
    import cv2

    # fmax maps NaN to 0; OpenCV's saturating multiply then rounds and clips in one pass.
    clean = np.fmax(pixels, np.float32(0.0), dtype=np.float32).reshape(1, -1)
    return cv2.multiply(clean, float(2**bits - 1), dtype=cv2.CV_8U if bits == 8 else cv2.CV_16U)


def codes_to_float32(codes: np.ndarray, tables) -> np.ndarray:
    """Map 8- or 16-bit integer codes through float32 lookup tables, one per channel (or one for
    all), decoding and normalising in one step."""
    channels = codes.shape[2]
    tables = list(tables) if isinstance(tables, (list, tuple)) else [tables] * channels
    if codes.dtype == np.uint8:
        import cv2

        # One OpenCV lookup with a table per channel (OpenCV takes up to 4 channels at once).
        if channels <= 4:
            lut = np.stack(tables, axis=-1).reshape(1, 256, channels) if channels > 1 else tables[0].reshape(1, 256)
            return cv2.LUT(np.ascontiguousarray(codes), lut).reshape(codes.shape)
    elif codes.dtype != np.uint16:
        raise TypeError(f"lookup needs uint8 or uint16 codes, got {codes.dtype}")
    if all(t is tables[0] for t in tables):
        return np.take(tables[0], codes)
    out = np.empty(codes.shape, np.float32)
    for c, table in enumerate(tables):
        out[:, :, c] = np.take(table, codes[:, :, c])
    return out
