"""Pointwise kernels whose value for a pixel does not depend on the rows an array holds.

A vectorised library (numpy's ufunc loops, OpenCV, a BLAS) computes most elements of an array in
its vector loop and the last few in a tail of another instruction sequence: scalar code, a
one-pixel loop, fused multiply-adds or not. Which elements fall in the tail depends on the
array's length and on each element's offset from the array's start, and so does the last bit of
a transcendental or of a 3x3 product: a frame in bands of rows, or blended in strips, would then
differ from the same frame whole in the last pixels of each band (seen with OpenCV's
``transform`` on AVX2: one half-float step in an EXR). The vector width itself depends on the
CPU level numpy and OpenCV dispatch to (baseline x86-64-v2, AVX2, AVX-512).

:func:`rowwise` runs a kernel over whole rows laid out so that every row starts at a multiple of
``ROW_PIXELS`` pixels (at every level, a multiple of the vector width of any dtype and of the
unrolled loops) and the last row is followed by ``GUARD_PIXELS`` pixels the kernel computes and
the caller never sees. Every real pixel then goes through the same loop, in the same lane,
whatever rows the call holds and wherever they sit in the frame: the value of a pixel depends on
the pixel alone. That holds for any kernel whose value for an element depends on the element,
its offset modulo the vector width and whether it lies in the tail, which is what SIMD loops
are; it needs no knowledge of which library or CPU level runs the kernel.

What needs it: a kernel that is not a sequence of correctly rounded IEEE operations (``+``,
``-``, ``*``, ``/``, ``sqrt``, comparisons, min/max, casts between float widths): powers, cube
roots, exponentials, logarithms and trigonometry, OpenCV's matrix products and scaled
conversions, BLAS products. numpy's elementwise arithmetic gives the same bits on every level and
at every offset and needs no wrapper.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import DTypeLike

#: Each row of the kernel's buffer starts at a multiple of this many pixels: 64 float32 values
#: per channel are four AVX-512 vectors (one of 8-bit codes at 64 lanes).
ROW_PIXELS = 64
#: Pixels after the last row, computed and thrown away: the vector loop's tail falls there.
GUARD_PIXELS = ROW_PIXELS
# Values per block of rows handed to the kernel: its passes stay in the CPU cache (1 MiB of
# float32).
_BLOCK_VALUES = 1 << 18

Kernel = Callable[..., np.ndarray]


def padded_width(width: int) -> int:
    """The row pitch in pixels of :func:`rowwise`'s buffer for rows of ``width`` pixels."""
    return -(-max(1, width) // ROW_PIXELS) * ROW_PIXELS


def _as_rows(image: np.ndarray) -> np.ndarray:
    """``image`` as rows x pixels x channels: ``H x W x C`` as it is, ``H x W`` as one channel,
    a vector as one row, deeper arrays with their trailing axes as channels."""
    if image.ndim == 3:
        return image
    if image.ndim == 2:
        return image[:, :, None]
    if image.ndim < 2:
        return image.reshape(1, -1, 1)
    return image.reshape(image.shape[0], image.shape[1], -1)


def rowwise(
    kernel: Kernel,
    *images: np.ndarray,
    channels: int | None = None,
    dtype: DTypeLike = np.float32,
) -> np.ndarray:
    """``kernel(*pixels)`` for every pixel of ``images``, its value independent of where the
    pixel's row sits in the array (see the module's docstring).

    ``images`` share their rows and pixels (``H x W x C``; ``H x W`` is one channel, a vector
    one row); ``kernel`` takes one contiguous ``N x 1 x C`` array per image (whole rows of
    ``padded_width(W)`` pixels, then ``GUARD_PIXELS`` more; padding copies a row's last pixel)
    and returns ``N`` pixels of ``channels`` values (the first image's channel count by
    default) in any shape. It must be pointwise: a pixel's value may depend on that pixel of
    each image only. Returns a new array of the first image's shape (``channels`` channels)
    and ``dtype``.
    """
    first = np.asarray(images[0])
    rows = [_as_rows(np.asarray(image)) for image in images]
    height, width = rows[0].shape[:2]
    for image, r in zip(images, rows):
        if r.shape[:2] != (height, width):
            raise ValueError(f"rowwise: images of shapes {first.shape} and {np.shape(image)} differ in rows or pixels")
    if channels is not None and first.ndim != 3:
        raise ValueError(f"rowwise: channels= needs H x W x C images, got shape {first.shape}")
    depth = rows[0].shape[2] if channels is None else channels
    out_shape = first.shape if channels is None else (height, width, channels)
    out = np.empty((height, width, depth), dtype)
    if out.size == 0:
        return out.reshape(out_shape)
    pitch = padded_width(width)
    widest = max([r.shape[2] for r in rows] + [depth])
    block = max(1, min(height, _BLOCK_VALUES // (pitch * widest)))
    # Rows already at the pitch (widths of whole vectors: 1920, 3840) are handed over as they
    # are, the next row's first pixels as the guard; the others, and the last block, are copied
    # into a padded buffer.
    direct = [pitch == width and r.flags.c_contiguous for r in rows]
    buffers = [np.empty((block * pitch + GUARD_PIXELS, 1, r.shape[2]), r.dtype) for r in rows]
    for y0 in range(0, height, block):
        n = min(block, height - y0)
        size = n * pitch + GUARD_PIXELS
        views = []
        for r, buf, as_is in zip(rows, buffers, direct):
            if as_is and y0 + n < height:
                views.append(r[y0 : y0 + n + 1].reshape(-1, 1, r.shape[2])[:size])
                continue
            grid = buf[: n * pitch].reshape(n, pitch, r.shape[2])
            grid[:, :width] = r[y0 : y0 + n]
            grid[:, width:] = r[y0 : y0 + n, width - 1 : width]
            buf[n * pitch : size] = r[y0 + n - 1, width - 1]
            views.append(buf[:size])
        values = np.asarray(kernel(*views)).reshape(-1)
        if values.size != size * depth:
            raise ValueError(f"rowwise: the kernel gave {values.size} values for {size} pixels")
        out[y0 : y0 + n] = values[: n * pitch * depth].reshape(n, pitch, depth)[:, :width]
    return out.reshape(out_shape)


__all__ = ["GUARD_PIXELS", "ROW_PIXELS", "padded_width", "rowwise"]
