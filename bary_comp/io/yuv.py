"""Decoded video planes to RGB: Y'CbCr matrices, limited and full range, chroma upsampling.

A decoded frame's planes are copied out of FFmpeg's buffers as numpy arrays (``Planes``), so a
decoder can keep a few of them small and the conversion to float32 RGB runs outside its lock.

- Matrices are the Y'CbCr coefficients (Kr, Kb) of the stream's ``colorspace`` tag.
- Limited range: Y' = (Y - 16*2^(n-8)) / (219*2^(n-8)), C' = (C - 128*2^(n-8)) / (224*2^(n-8));
  full range: Y' = Y / (2^n - 1), C' = (C - 2^(n-1)) / (2^n - 1). Alpha is always full range.
- Subsampled chroma is upsampled by repeating each sample, as FFmpeg's unscaled YUV->RGB
  converters do (chroma is not interpolated).
- RGB is clipped to [0, 1], as any conversion to RGB codes does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: (Kr, Kb) by matrix name (ITU-T H.273 MatrixCoefficients).
MATRICES = {
    "bt709": (0.2126, 0.0722),
    "bt601": (0.299, 0.114),
    "smpte240m": (0.212, 0.087),
    "fcc": (0.30, 0.11),
    "bt2020nc": (0.2627, 0.0593),
}


@dataclass(frozen=True)
class Planes:
    """One decoded frame: ``planes`` in the pixel format's order (Y, Cb, Cr[, A] or G, B, R[, A]),
    each ``h x w`` uint8 or uint16 at its own (possibly subsampled) size."""

    planes: tuple[np.ndarray, ...]  # one plane: grey (Y' alone)
    bits: int
    rgb: bool
    width: int
    height: int


def supported(format_name: str) -> bool:
    """Planar formats whose components each have a plane of their own (what FFmpeg's software
    decoders of the supported codecs output: Y'CbCr[A], GBR[A] or grey), little-endian, up to 16
    bits; and packed 8-bit RGB."""
    import av

    fmt = av.VideoFormat(format_name)
    if fmt.name in _PACKED_RGB:
        return True
    comps = fmt.components
    return (
        not fmt.has_palette
        and not fmt.is_big_endian
        and not fmt.is_bayer
        and len(comps) in (1, 3, 4)
        and len({c.plane for c in comps}) == len(comps)
        and all(0 < c.bits <= 16 for c in comps)
        and (fmt.is_rgb == fmt.name.startswith("gbr"))
    )


# Packed 8-bit RGB (FFV1 writes bgr0/bgra): bytes per pixel and the byte of R, G, B (and A).
_PACKED_RGB = {
    "bgr0": (4, 2, 1, 0, None),
    "bgra": (4, 2, 1, 0, 3),
    "rgb0": (4, 0, 1, 2, None),
    "rgba": (4, 0, 1, 2, 3),
    "rgb24": (3, 0, 1, 2, None),
    "bgr24": (3, 2, 1, 0, None),
}


def planes_of(frame) -> Planes:
    """Copy a decoded ``av.VideoFrame``'s planes (they live in buffers the decoder reuses)."""
    fmt = frame.format
    if fmt.name in _PACKED_RGB:
        step, r, g, b, a = _PACKED_RGB[fmt.name]
        plane = frame.planes[0]
        rows = np.frombuffer(plane, dtype=np.uint8).reshape(plane.height, plane.line_size)
        pixels = rows[:, : frame.width * step].reshape(frame.height, frame.width, step)
        order = (g, b, r) + (() if a is None else (a,))  # the order of FFmpeg's planar gbr(a)p
        return Planes(tuple(np.array(pixels[:, :, i]) for i in order), 8, True, frame.width, frame.height)
    bits = max(c.bits for c in fmt.components)
    dtype = np.dtype("<u2") if bits > 8 else np.dtype(np.uint8)
    planes: list[np.ndarray] = []
    for plane in frame.planes:
        stored = np.frombuffer(plane, dtype=dtype).reshape(plane.height, plane.line_size // dtype.itemsize)
        planes.append(np.array(stored[:, : plane.width]))
    return Planes(tuple(planes), bits, fmt.name.startswith("gbr"), frame.width, frame.height)


def _full_size(plane: np.ndarray, height: int, width: int) -> np.ndarray:
    """A chroma plane at the luma size, each sample repeated over the pixels it covers (a plane
    subsampled by 2^k holds ceil(size / 2^k) samples; the last may cover fewer pixels)."""
    h, w = plane.shape
    if h != height:
        plane = np.repeat(plane, -(-height // h), axis=0)[:height]
    if w != width:
        plane = np.repeat(plane, -(-width // w), axis=1)[:, :width]
    return plane


def planes_to_rgb(frame: Planes, matrix: str, full_range: bool) -> np.ndarray:
    """Float32 ``H x W x 3`` (RGB), ``x 4`` (RGBA) or ``x 1`` (grey) in [0, 1] from one frame's
    planes."""
    height, width = frame.height, frame.width
    top = float(2**frame.bits - 1)
    if len(frame.planes) == 1:
        offset, gain = (
            (0.0, 1.0 / top) if full_range else (16.0 * 2 ** (frame.bits - 8), 1.0 / (219.0 * 2 ** (frame.bits - 8)))
        )
        grey = (frame.planes[0].astype(np.float32) - np.float32(offset)) * np.float32(gain)
        return np.clip(grey, 0.0, 1.0, out=grey)[:, :, None]
    alpha = frame.planes[3] if len(frame.planes) > 3 else None
    out = np.empty((height, width, 3 + (alpha is not None)), np.float32)
    if frame.rgb:
        g, b, r = frame.planes[:3]
        for channel, plane in enumerate((r, g, b)):
            np.multiply(plane, np.float32(1.0 / top), out=out[:, :, channel], casting="unsafe")
    else:
        kr, kb = MATRICES[matrix]
        kg = 1.0 - kr - kb
        scale = float(2 ** (frame.bits - 8))
        if full_range:
            y_offset, y_gain, c_offset, c_gain = 0.0, 1.0 / top, 2.0 ** (frame.bits - 1), 1.0 / top
        else:
            y_offset, y_gain, c_offset, c_gain = (
                16.0 * scale,
                1.0 / (219.0 * scale),
                128.0 * scale,
                1.0 / (224.0 * scale),
            )
        y = frame.planes[0].astype(np.float32)
        y -= np.float32(y_offset)
        y *= np.float32(y_gain)
        cb, cr = (p.astype(np.float32) for p in frame.planes[1:3])
        for c in (cb, cr):
            c -= np.float32(c_offset)
            c *= np.float32(c_gain)
        # The chroma terms of R, G and B at the chroma planes' own size (a quarter of the pixels
        # for 4:2:0), then repeated over the pixels they cover and added to Y'.
        # R = Y' + 2(1-Kr) Cr', B = Y' + 2(1-Kb) Cb', G from Y' = Kr R + Kg G + Kb B.
        cr_r, cb_b = 2.0 * (1.0 - kr), 2.0 * (1.0 - kb)
        terms = (
            cr * np.float32(cr_r),
            cr * np.float32(-kr * cr_r / kg) + cb * np.float32(-kb * cb_b / kg),
            cb * np.float32(cb_b),
        )
        for channel, term in enumerate(terms):
            np.add(y, _full_size(term, height, width), out=out[:, :, channel])
    if alpha is not None:
        np.multiply(alpha, np.float32(1.0 / top), out=out[:, :, 3], casting="unsafe")
    np.clip(out, 0.0, 1.0, out=out)
    return out
