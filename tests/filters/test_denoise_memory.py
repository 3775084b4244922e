"""No denoise filter makes memory grow with the length of the sequence: the temporal one reads
its neighbours through the pipeline's window, which is released as the render moves on."""

import tracemalloc

import numpy as np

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
            jobs=2,
        )
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def test_peak_memory_does_not_grow_with_the_sequence(tmp_path):
    rng = np.random.default_rng(1801)
    for label in ("T0", "T1", "W"):
        write_sequence(
            tmp_path / label,
            label.lower(),
            {f: rng.random((H, W, 3)).astype(np.float32) for f in range(1, 41)},
            ext="exr",
            pixel_type="half",
        )
    chain = "denoise_temporal=radius_frames=3,denoise=method=nlmeans"
    peak_mb(tmp_path, "1-4", chain)  # warm-up: imports and first-use caches
    short, long = peak_mb(tmp_path, "1-10", chain), peak_mb(tmp_path, "1-40", chain)
    # Keeping the 30 extra frames' W (or their intermediates) would add 30 frames or more.
    assert long < short + 8 * FRAME_MB, (short, long, FRAME_MB)
