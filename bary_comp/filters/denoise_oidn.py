"""Intel Open Image Denoise (OIDN) on the CPU, through the ``pyoidn`` package.

OIDN is the denoiser the renderers ship (Blender, Arnold, RenderMan, Houdini): a U-Net trained on
path-traced images, given the noisy colour and, optionally, the render's albedo and normal
passes. Here it runs its ``RT`` filter on W as a high-dynamic-range image (``hdr``: values above
1 pass) with ``inputScale`` 1, so that no statistic of the whole frame (OIDN's automatic
exposure) enters the result: a band of rows with enough rows around it gives the whole frame's
result bit for bit (:data:`CONTEXT_ROWS`, :data:`ALIGN_ROWS`, docs/filters-in-bands.md).

One OIDN device per process, made on first use with OIDN's defaults (every core; the
``OIDN_NUM_THREADS`` environment variable sets fewer), and one OIDN filter per kind of call
(quality, which passes), reused; calls are serialised by a lock, as OIDN's filters are not
re-entrant and OIDN already uses every core on one image.

OIDN picks its CPU kernels at run time (SSE4, AVX2, AVX-512, AMX): two machines with different
instruction sets give results that differ by float rounding, not bit for bit. On one machine the
result does not depend on the thread count, on bands or on the frame's neighbours.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from .errors import FilterError

#: OIDN's quality levels (``OIDN_QUALITY_*``): high for final frames, balanced, fast for previews.
QUALITIES = {"high": 6, "balanced": 5, "fast": 4}
#: OIDN's tile overlap (its ``tileOverlap`` after commit, every quality and pass set of 2.5): the
#: rows of context beyond which a pixel's result no longer changes. Checked against the library
#: by tests/filters/test_filters_denoise_oidn.py.
CONTEXT_ROWS = 96
#: OIDN's tile alignment (``tileAlignment``): the U-Net pools four times, so its result is the
#: same on a band only where the band starts on the frame's grid of 16 rows.
ALIGN_ROWS = 16
_FLOAT3 = 3  # OIDN_FORMAT_FLOAT3


def _pyoidn():
    try:
        import pyoidn
    except ImportError as exc:  # a broken install: pyoidn is a dependency of bary-comp
        raise FilterError(
            f"denoise: method=oidn needs the pyoidn package, which does not import here ({exc}); "
            "install it (pip install pyoidn) or choose another method (bilateral, nlmeans, tv, "
            "wavelet, guided)"
        ) from None
    return pyoidn


def available() -> bool:
    """Whether OIDN can run here (pyoidn imports and OIDN supports this CPU)."""
    try:
        return bool(_pyoidn().Device.is_cpu_available())
    except FilterError:
        return False


def version() -> str:
    """OIDN's library version (``2.5.1``), for messages and records."""
    device = _RUNNER.device()
    v = int(device.get_int("version"))
    return f"{v // 10000}.{v // 100 % 100}.{v % 100}"


class _Runner:
    """The process's OIDN device and its filters, used under one lock."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._device: Any = None
        self._filters: dict[tuple, Any] = {}

    def device(self):
        with self._lock:
            return self._make_device()

    def _make_device(self):
        if self._device is None:
            pyoidn = _pyoidn()
            if not pyoidn.Device.is_cpu_available():
                raise FilterError(
                    "denoise: method=oidn: Open Image Denoise does not support this CPU (it needs SSE4.1)"
                )
            device = pyoidn.Device(pyoidn.OIDN_DEVICE_TYPE_CPU)
            device.commit()
            _check(device, "starting the CPU device")
            self._device = device
        return self._device

    def run(self, colour: np.ndarray, albedo: np.ndarray | None, normal: np.ndarray | None, quality: str) -> np.ndarray:
        out = np.empty_like(colour)
        with self._lock:
            device = self._make_device()
            key = (quality, albedo is not None, normal is not None)
            flt = self._filters.get(key)
            if flt is None:
                flt = _pyoidn().Filter(device, "RT")
                _check(device, "making its RT filter")
                flt.set_bool("hdr", True)
                flt.set_bool("cleanAux", False)  # a few-sample render's passes are noisy too
                flt.set_float("inputScale", 1.0)
                flt.set_int("quality", QUALITIES[quality])
                self._filters[key] = flt
            flt.set_image("color", colour, _FLOAT3)
            flt.set_image("output", out, _FLOAT3)
            for name, image in (("albedo", albedo), ("normal", normal)):
                if image is not None:
                    flt.set_image(name, image, _FLOAT3)
            flt.commit()
            _check(device, "setting up its filter")
            flt.execute()
            _check(device, "denoising")
        return out


def _check(device, doing: str) -> None:
    from pyoidn.capi import oidn_Capi, oidn_ffi

    message = oidn_ffi.new("const char**")
    code = int(oidn_Capi.oidnGetDeviceError(device._device, message))
    if code:
        text = oidn_ffi.string(message[0]).decode("utf-8", "replace") if message[0] != oidn_ffi.NULL else "no message"
        raise FilterError(f"denoise: method=oidn: Open Image Denoise failed {doing} (error {code}: {text})")


_RUNNER = _Runner()


def oidn_rgb(
    colour: np.ndarray, albedo: np.ndarray | None = None, normal: np.ndarray | None = None, *, quality: str = "high"
) -> np.ndarray:
    """OIDN's ``RT`` filter on a linear ``H x W x 3`` float32 image (finite, >= 0; HDR allowed),
    with optional albedo (in [0, 1]) and normal (in [-1, 1]) passes of the same shape."""
    if quality not in QUALITIES:
        raise FilterError(f"denoise: quality must be one of {', '.join(QUALITIES)}, got {quality!r}")
    if normal is not None and albedo is None:
        # OIDN's models take a normal pass only together with an albedo pass.
        raise FilterError("denoise: method=oidn takes a normal pass only with an albedo pass (albedo=...)")
    images = [np.ascontiguousarray(x, dtype=np.float32) if x is not None else None for x in (colour, albedo, normal)]
    for x in images:
        if x is not None and (x.ndim != 3 or x.shape != images[0].shape or x.shape[2] != 3):  # type: ignore[union-attr]
            raise FilterError(f"denoise: OIDN takes H x W x 3 images of one size, got {x.shape}")
    return _RUNNER.run(images[0], images[1], images[2], quality)  # type: ignore[arg-type]


def aligned_start(row0: int) -> int:
    """Rows to skip at the top of a band starting at frame row ``row0`` so that OIDN's pooling
    grid falls on the frame's (0 for a band at the top of the frame)."""
    return -row0 % ALIGN_ROWS


def band_rows_needed() -> int:
    """The halo of the band form: the context of every row of a band, plus the rows a band may
    skip to start on the grid of :data:`ALIGN_ROWS`."""
    return CONTEXT_ROWS + ALIGN_ROWS - 1
