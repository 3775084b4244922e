"""W filters in bands on files as renderers write them: tiles, MIP levels, a display window away
from (0, 0) and a data window smaller than it, written by OpenImageIO directly.

The band path reads each band's halo rows from these files (rows of tiles, rows outside the
data window); the reference is numpy on the values OpenImageIO reads back, in display-window
coordinates (0 outside the data window, the EXR convention), filtered by the documented
definitions (tests/filters/references.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.pipeline import banded
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.pipeline.runner import FrameRenderer, run_plan
from tests.exrfiles import stored, write_exr
from tests.filters import references as ref

DISPLAY = (5, 3, 37, 45)  # x, y, width, height: odd, not at the origin
FRAMES = (1, 2, 3)
#: label -> (data window, tile size or None for scanlines): T1 and W tiled with MIP levels,
#: W's data window inside the display window on every side.
LAYOUT = {
    "T0": ((5, 3, 37, 45), None),
    "T1": ((5, 3, 37, 45), (8, 8)),
    "W": ((8, 7, 30, 36), (16, 16)),
}
CHAIN = "blur=sigma_px=2,temporal=kind=box:radius_frames=1"


def write_inputs(root) -> dict[str, dict[int, object]]:
    rng = np.random.default_rng(20261216)
    files: dict[str, dict[int, object]] = {}
    for label, ((x, y, w, h), tile) in LAYOUT.items():
        for f in FRAMES:
            pixels = rng.random((h, w, 3), dtype=np.float32) * (1.1 if label == "W" else 2.0)
            path = root / label / f"{label.lower()}.{f:04d}.exr"
            files.setdefault(label, {})[f] = write_exr(
                path, pixels, pixel_type="float", origin=(x, y), display=DISPLAY, tile=tile, mip=tile is not None
            )
    return files


def render(root, out, monkeypatch, *, whole: bool) -> np.ndarray:
    monkeypatch.setattr(banded, "BAND_ROWS", 8)
    monkeypatch.setattr(banded, "HALO_FACTOR", 1)
    if whole:
        monkeypatch.setenv(banded.WHOLE_FRAMES_ENV, "1")
    else:
        monkeypatch.delenv(banded.WHOLE_FRAMES_ENV, raising=False)
    ins = [str(root / label) for label in ("T0", "T1", "W")]
    plan = make_plan(*ins, str(out / "c.####.exr"), RenderOptions(chain=CHAIN, frames=(2,), exr_type="float"))
    assert FrameRenderer(plan).streams_in_bands() is not whole
    run_plan(plan)
    return out / "c.0002.exr"


@pytest.fixture
def inputs(tmp_path):
    return write_inputs(tmp_path)


def test_bands_read_tiles_and_windows_as_numpy_does(tmp_path, monkeypatch, inputs):
    path = render(tmp_path, tmp_path / "bands", monkeypatch, whole=False)
    w = {f: ref.gaussian_blur(stored(inputs["W"][f]), 2.0, 8) for f in FRAMES}
    want = ref.blend(stored(inputs["T0"][2]), stored(inputs["T1"][2]), ref.temporal(w, 2, 1, kind="box"))
    got = stored(path)
    assert got.shape == want.shape == (DISPLAY[3], DISPLAY[2], 3)
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)


@pytest.mark.cpu_levels
def test_bands_equal_whole_frames_on_tiles_and_windows(tmp_path, monkeypatch, inputs):
    bands = stored(render(tmp_path, tmp_path / "bands", monkeypatch, whole=False))
    whole = stored(render(tmp_path, tmp_path / "whole", monkeypatch, whole=True))
    np.testing.assert_array_equal(bands, whole)
