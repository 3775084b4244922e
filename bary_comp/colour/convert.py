"""Colour conversions of float32 ``H x W x C`` arrays between named spaces.

The common cases (no conversion; sRGB to and from linear Rec.709 primaries) run as numpy
kernels; everything else goes through OpenColorIO inside OpenImageIO, except spaces of a file's
own primaries that no OCIO space has (``file_primaries``): those are converted by a 3x3 matrix to
the nearest linear OCIO space. Alpha is never converted: callers pass colour channels only.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bary_comp.colour.config import LINEAR_REC709, SRGB, ColourConfig
from bary_comp.colour.file_primaries import METHOD, FilePrimaries, matrix_kernel, rgb_to_rgb
from bary_comp.colour.transfer import decode_lut, linear_to_srgb, srgb_to_linear
from bary_comp.errors import UsageError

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
    matrix: tuple[tuple[float, ...], ...] | None = None  # the file-primaries matrix, when one is used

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
    if FilePrimaries.parse(src) or FilePrimaries.parse(dst):
        return _matrix_conversion(cfg, src, dst)
    if cfg.equivalent(src, dst) or cfg.is_data(src) or cfg.is_data(dst):
        return Conversion(src, dst, None)
    if cfg.equivalent(src, SRGB) and cfg.equivalent(dst, LINEAR_REC709):
        return Conversion(src, dst, srgb_to_linear)
    if cfg.equivalent(src, LINEAR_REC709) and cfg.equivalent(dst, SRGB):
        return Conversion(src, dst, linear_to_srgb)
    return Conversion(src, dst, _ocio_kernel(cfg, src, dst))


def _linear_anchor(cfg: ColourConfig, name: str) -> str:
    """A linear space with known primaries that ``name`` converts to without a matrix of ours:
    itself, its OCIO linear counterpart, else linear Rec.709 (OCIO converts the rest)."""
    if cfg.is_data(name):
        return name
    chroma = cfg.chromaticities(name)
    if chroma and cfg.is_linear(name):
        return name
    if chroma:
        return cfg.space_with(chroma, linear=True) or LINEAR_REC709
    return LINEAR_REC709


def _matrix_conversion(cfg: ColourConfig, src: str, dst: str) -> Conversion:
    """``src`` or ``dst`` (or both) in a file's own primaries: a matrix between the primaries,
    then (or before) the OCIO conversion from (or to) the other space's linear anchor."""
    if src == dst or cfg.is_data(src) or cfg.is_data(dst):
        return Conversion(src, dst, None)
    src_lin, dst_lin = _linear_anchor(cfg, src), _linear_anchor(cfg, dst)
    # OpenImageIO knows the primaries of the anchors by name, whatever the config.
    matrix = rgb_to_rgb(cfg.exact_chromaticities(src_lin), cfg.exact_chromaticities(dst_lin))
    apply = matrix_kernel(matrix)
    before = conversion(cfg, src, src_lin) if src_lin != src else None
    after = conversion(cfg, dst_lin, dst) if dst_lin != dst else None

    def chained(array: np.ndarray) -> np.ndarray:
        array = before(array) if before is not None else array
        array = apply(array)
        return after(array) if after is not None else array

    kernel = apply if before is None and after is None else chained
    return Conversion(src, dst, kernel, tuple(tuple(float(v) for v in row) for row in matrix))


def matrix_note(conv: Conversion) -> str | None:
    """The file-primaries matrix ``conv`` uses, for summaries and ``inspect``; None without one."""
    if conv.matrix is None:
        return None
    rows = "; ".join(" ".join(f"{v:.6f}" for v in row) for row in conv.matrix)
    return f"{conv.src} -> {conv.dst}: {METHOD}, in linear light [{rows}]"


def display_view_kernel(cfg: ColourConfig, src: str, display: str, view: str | None) -> Kernel:
    """An OCIO display/view transform from the scene-linear ``src``."""
    import OpenImageIO as oiio

    if display not in cfg.displays():
        raise UsageError(f"--display: unknown display {display!r}; valid: {', '.join(cfg.displays())}")
    if view not in cfg.views(display):
        raise UsageError(f"--view: unknown view {view!r} for {display}; valid: {', '.join(cfg.views(display))}")
    if FilePrimaries.parse(src):  # OCIO knows no such space: to its linear Rec.709 first
        to_known = conversion(cfg, src, LINEAR_REC709)
        view_known = display_view_kernel(cfg, LINEAR_REC709, display, view)
        return lambda array: view_known(to_known(array))

    def run(array: np.ndarray) -> np.ndarray:
        return _through_imagebuf(
            array,
            lambda buf: oiio.ImageBufAlgo.ociodisplay(
                buf, display, view, src, "", False, False, "", "", colorconfig=cfg.path, nthreads=1
            ),
        )

    return run
