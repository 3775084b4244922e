"""The anchor tests' harness: small float EXR inputs, a render through the CLI in process,
and the comparison of its float EXR output with a numpy reference.

Inputs and outputs are 32-bit float EXR (linear Rec.709, the working space of such inputs),
so nothing is converted or quantised on the way: the only differences left between the
output and a float64 reference are float32 rounding in the pipeline.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from tests.imagefiles import read_file, write_sequence

from . import references as ref

#: float32 rounding of a short chain of float32 operations, relative to the values' scale:
#: about a hundred ulps (the cube roots and powers of the colour moves lose a few each).
F32_TOL = 1e-5


def smooth_weights(rng, h, w, c=3, lo=0.03, hi=0.97):
    """Random weights in [lo, hi]: coarse noise upsampled, so blurs have something to do
    without every value being noise."""
    coarse = rng.random((h // 4 + 2, w // 4 + 2, c))
    ys, xs = np.linspace(0, coarse.shape[0] - 1.001, h), np.linspace(0, coarse.shape[1] - 1.001, w)
    y0, x0 = ys.astype(int), xs.astype(int)
    fy, fx = (ys - y0)[:, None, None], (xs - x0)[None, :, None]
    up = (
        coarse[y0][:, x0] * (1 - fy) * (1 - fx)
        + coarse[y0 + 1][:, x0] * fy * (1 - fx)
        + coarse[y0][:, x0 + 1] * (1 - fy) * fx
        + coarse[y0 + 1][:, x0 + 1] * fy * fx
    )
    up += 0.15 * rng.standard_normal(up.shape)
    return (lo + (hi - lo) * (up - up.min()) / (up.max() - up.min())).astype(np.float32)


def write_inputs(root: Path, t0: dict, t1: dict, w: dict) -> dict:
    """Write T0, T1 and W sequences (frame -> float32 H x W x C) as 32-bit float EXR and return
    the values stored in the files, read back with OpenImageIO."""
    stored = {}
    for label, frames in (("T0", t0), ("T1", t1), ("W", w)):
        folder = write_sequence(root / label, label.lower(), frames, ext="exr", pixel_type="float")
        stored[label] = {f: read_file(folder / f"{label.lower()}.{f:04d}.exr").astype(np.float64) for f in frames}
    return stored


def random_inputs(root: Path, rng, *, frames=(1,), size=(12, 16), w_channels=3, w=None):
    """T0 and T1 random in [0, 1.5) (T1 brighter on average, so the two differ everywhere by a
    margin), W smooth random weights unless given; written and read back."""
    h, wd = size
    t0 = {f: (rng.random((h, wd, 3)) * 0.7).astype(np.float32) for f in frames}
    t1 = {f: (0.8 + rng.random((h, wd, 3)) * 0.7).astype(np.float32) for f in frames}
    if w is None:
        w = {f: smooth_weights(rng, h, wd, w_channels) for f in frames}
    return write_inputs(root, t0, t1, w)


def render(root: Path, *args) -> dict:
    """Render ``root``'s T0/T1/W through the CLI to 32-bit float EXR; frame -> float64 array."""
    out = root / "out"
    result = CliRunner().invoke(
        render_app,
        [
            str(root / "T0"),
            str(root / "T1"),
            str(root / "W"),
            "-o",
            str(out / "c.####.exr"),
            "--exr-type",
            "float",
            "-q",
            *map(str, args),
        ],
    )
    assert result.exit_code == 0 and "Traceback" not in (result.output or ""), result.output
    return {int(p.name.split(".")[1]): read_file(p).astype(np.float64) for p in sorted(out.iterdir())}


def linear_from_display(display_filter):
    """A reference of a display-encoded filter as seen in the linear blend space."""
    return lambda w: ref.srgb_decode(display_filter(ref.srgb_encode(w)))


def assert_composite(got, stored, frame, w_ref, *, clamp=True, tol=F32_TOL):
    """The rendered frame equals the blend of the stored T0/T1 with the reference weights."""
    want = ref.blend(stored["T0"][frame], stored["T1"][frame], w_ref, clamp=clamp)
    err = np.abs(got[frame] - want)
    worst = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() <= tol * max(1.0, np.abs(want).max()), (
        f"frame {frame}: max error {err.max():.3g} at {worst}: got {got[frame][worst]!r}, want {want[worst]!r}"
    )
