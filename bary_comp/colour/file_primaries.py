"""Linear colour spaces given by an EXR file's ``chromaticities`` that no OCIO space matches.

Such a space is named by its primaries and white (``Linear (EXR chromaticities r=... w=...)``),
so the name carries everything a conversion needs and is the same in every process that reads
the file. Conversions to and from it are 3x3 matrices computed by colour-science from the
primaries, with Bradford chromatic adaptation between different whites (as OCIO's and Nuke's
matrix transforms do).
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from bary_comp.rowwise import rowwise

#: How the matrices are made, for summaries and ``inspect``.
METHOD = "colour-science matrix from the file's chromaticities, Bradford adaptation"

_PREFIX = "Linear (EXR chromaticities "
_NAME = re.compile(r"Linear \(EXR chromaticities r=(\S+),(\S+) g=(\S+),(\S+) b=(\S+),(\S+) w=(\S+),(\S+)\)")


def _text(value: float) -> str:
    # The shortest text that reads back as the same float32: the file stores float32 values.
    return np.format_float_positional(np.float32(value), trim="-")


@dataclass(frozen=True)
class FilePrimaries:
    """``(xr, yr, xg, yg, xb, yb, xw, yw)`` as stored in the file (float32 values)."""

    chromaticities: tuple[float, ...]

    @property
    def name(self) -> str:
        t = [_text(c) for c in self.chromaticities]
        return f"{_PREFIX}r={t[0]},{t[1]} g={t[2]},{t[3]} b={t[4]},{t[5]} w={t[6]},{t[7]})"

    @classmethod
    def parse(cls, name: str) -> FilePrimaries | None:
        """The primaries named by ``name``, or None for any other (OCIO) name."""
        if not name.startswith(_PREFIX):
            return None
        match = _NAME.fullmatch(name)
        if match is None:
            return None
        return cls(tuple(float(np.float32(v)) for v in match.groups()))


def _colour():
    # colour-science warns at import that matplotlib (its plotting) is absent; nothing here plots.
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message='"Matplotlib" related API')
        import colour
    return colour


def _colourspace(colour, chromaticities: tuple[float, ...]):
    primaries = np.array(chromaticities[:6], dtype=np.float64).reshape(3, 2)
    white = np.array(chromaticities[6:], dtype=np.float64)
    return colour.RGB_Colourspace(
        "file", primaries, white, use_derived_matrix_RGB_to_XYZ=True, use_derived_matrix_XYZ_to_RGB=True
    )


@lru_cache(maxsize=32)
def rgb_to_rgb(src: tuple[float, ...], dst: tuple[float, ...]) -> np.ndarray:
    """3x3 matrix from linear RGB with ``src`` chromaticities to linear RGB with ``dst``'s,
    Bradford-adapted from ``src``'s white to ``dst``'s; ValueError when either set of primaries
    gives none (collinear primaries; a zero y, which colour-science divides by, is refused by
    :func:`check`)."""
    colour = _colour()
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a degenerate set is refused below, not warned about
        try:
            matrix = colour.matrix_RGB_to_RGB(
                _colourspace(colour, src), _colourspace(colour, dst), chromatic_adaptation_transform="Bradford"
            )
        except (np.linalg.LinAlgError, ZeroDivisionError, ValueError) as exc:
            raise ValueError(f"no RGB-to-XYZ matrix for these primaries ({exc})") from None
    matrix = np.asarray(matrix, dtype=np.float64)
    if not np.all(np.isfinite(matrix)):
        raise ValueError("the primaries give no finite RGB-to-XYZ matrix")
    matrix.setflags(write=False)
    return matrix


def check(chromaticities: tuple[float, ...]) -> str | None:
    """Why these chromaticities are no usable set of primaries, or None when they are."""
    if len(chromaticities) != 8 or not all(np.isfinite(chromaticities)):
        return "they are not 8 finite numbers"
    if any(y == 0 for y in chromaticities[1::2]) or chromaticities[7] < 0:
        # colour-science's division by zero gives 0, not an error: refused here instead.
        return "a primary or the white has y = 0, or the white a negative y"
    try:
        rgb_to_rgb(tuple(chromaticities), tuple(chromaticities))
    except ValueError as exc:
        return str(exc)
    return None


def matrix_kernel(matrix: np.ndarray):
    """A kernel applying ``matrix`` to float32 ``H x W x C`` colour (C = 3, or 1: grey, converted
    as R = G = B and read back from R, as the OCIO kernels do). NaN/Inf pass through (the
    loader's NaN policy then applies), spread to the pixel's other channels by the product.

    OpenCV's ``transform`` runs the 3x3 product in about a tenth of the time of numpy's
    ``(N, 3) @ (3, 3)`` matmul (1080p: 11 ms against 104 ms), row by row at one vector phase
    (``bary_comp.rowwise``: it rounds an array's last pixels otherwise than the others, and a
    band read from a file is converted alone)."""
    import cv2

    full = np.array(matrix, dtype=np.float64)
    first_row = full[:1].copy()

    def grey(pixels: np.ndarray) -> np.ndarray:
        return cv2.transform(np.repeat(pixels, 3, axis=2), first_row)

    def run(array: np.ndarray) -> np.ndarray:
        rgb = np.asarray(array, dtype=np.float32)
        if rgb.shape[2] == 1:
            return rowwise(grey, rgb)
        return rowwise(lambda pixels: cv2.transform(pixels, full), rgb)

    return run
