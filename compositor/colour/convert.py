"""Colour conversions of float32 ``H x W x C`` arrays between named spaces.

The common cases (no conversion; sRGB to and from linear Rec.709 primaries) run as numpy
kernels; everything else goes through OpenColorIO inside OpenImageIO. Alpha is never converted:
callers pass colour channels only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from compositor.colour.config import LINEAR_REC709, SRGB, ColourConfig
from compositor.colour.transfer import decode_lut, linear_to_srgb, srgb_to_linear
from compositor.errors import UsageError

Kernel = Callable[[np.ndarray], np.ndarray]


def _ocio_kernel(cfg: ColourConfig, src: str, dst: str) -> Kernel:
    def run(array: np.ndarray) -> np.ndarray:
        return _through_imagebuf(array, lambda buf: _colorconvert(buf, cfg, src, dst))

    return run


def _colorconvert(buf, cfg: ColourConfig, src: str, dst: str):
    import OpenImageIO as oiio

    return oiio.ImageBufAlgo.colorconvert(buf, src, dst, False, colorconfig=cfg.path, nthreads=1)


def _through_imagebuf(array: np.ndarray, op) -> np.ndarray:
    import OpenImageIO as oiio

    grey = array.shape[2] == 1
    rgb = np.repeat(array, 3, axis=2) if grey else array
    out = op(oiio.ImageBuf(np.ascontiguousarray(rgb)))
    if out.has_error:
        raise UsageError(f"colour conversion failed: {out.geterror()}")
    pixels = out.get_pixels(oiio.FLOAT)
    return pixels[:, :, :1].copy() if grey else pixels


@dataclass(frozen=True)
class Conversion:
    """A conversion from ``src`` to ``dst``; ``kernel`` is None when they are the same space."""

    src: str
    dst: str
    kernel: Kernel | None

    def __call__(self, array: np.ndarray) -> np.ndarray:
        return array if self.kernel is None else self.kernel(array)

    def decode_lut(self, bits: int) -> np.ndarray | None:
        """A lookup from ``bits``-bit codes straight to converted floats, when one exists."""
        if self.kernel is None:
            return decode_lut(bits, srgb=False)
        if self.kernel is srgb_to_linear:
            return decode_lut(bits, srgb=True)
        return None


def conversion(cfg: ColourConfig, src: str, dst: str) -> Conversion:
    if cfg.equivalent(src, dst) or cfg.is_data(src) or cfg.is_data(dst):
        return Conversion(src, dst, None)
    if cfg.equivalent(src, SRGB) and cfg.equivalent(dst, LINEAR_REC709):
        return Conversion(src, dst, srgb_to_linear)
    if cfg.equivalent(src, LINEAR_REC709) and cfg.equivalent(dst, SRGB):
        return Conversion(src, dst, linear_to_srgb)
    return Conversion(src, dst, _ocio_kernel(cfg, src, dst))


def display_view_kernel(cfg: ColourConfig, src: str, display: str, view: str) -> Kernel:
    """An OCIO display/view transform from the scene-linear ``src``."""
    import OpenImageIO as oiio

    if display not in cfg.displays():
        raise UsageError(f"--display: unknown display {display!r}; valid: {', '.join(cfg.displays())}")
    if view not in cfg.views(display):
        raise UsageError(f"--view: unknown view {view!r} for {display}; valid: {', '.join(cfg.views(display))}")

    def run(array: np.ndarray) -> np.ndarray:
        return _through_imagebuf(
            array,
            lambda buf: oiio.ImageBufAlgo.ociodisplay(
                buf, display, view, src, "", False, False, "", "", colorconfig=cfg.path, nthreads=1
            ),
        )

    return run
