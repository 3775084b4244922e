"""No denoise filter makes memory grow with the length of the sequence: the temporal one reads
its neighbours through the pipeline's window, which is released as the render moves on."""

import tracemalloc

import numpy as np
import pytest

from bary_comp import filters, render
from tests.imagefiles import write_sequence

H, W = 96, 128
FRAME_MB = H * W * 3 * 4 / 1e6


def peak_mb(root, frames: str, chain: str) -> float:
    out = root / f"out{frames}"
    tracemalloc.start()
    try:
        render(
            str(root / "T0"),
            str(root / "T1"),
            str(root / "W"),
            str(out / "c.####.exr"),
            chain=filters.parse(chain),
            frames=frames,
            jobs=1,
        )
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize(
    "chain",
    [
        "denoise_temporal=radius_frames=3,denoise=method=nlmeans",
        "denoise=quality=fast,denoise_temporal",  # OIDN (its scratch is native: see benchmarks/denoise_cost.py)
    ],
)
def test_peak_memory_does_not_grow_with_the_sequence(tmp_path, chain):
    rng = np.random.default_rng(1801)
    for label in ("T0", "T1", "W"):
        write_sequence(
            tmp_path / label,
            label.lower(),
            {f: rng.random((H, W, 3)).astype(np.float32) for f in range(1, 41)},
            ext="exr",
            pixel_type="half",
        )
    peak_mb(tmp_path, "1-4", chain)  # warm-up: imports and first-use caches
    short, long = peak_mb(tmp_path, "1-10", chain), peak_mb(tmp_path, "1-40", chain)
    # Keeping the 30 extra frames' W (or their intermediates) would add 30 frames or more. One
    # worker, so that the frames in flight at the peak do not vary with the threads' timing (with
    # two they varied by up to a dozen frames under load; with one the 40 frames peak 1.3-1.6
    # frames above the 10).
    assert long < short + 15 * FRAME_MB, (short, long, FRAME_MB)
