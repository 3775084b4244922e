"""The denoisers' defaults on frames Blender rendered (tests/data/cycles: Cycles, 16 samples per
pixel, read as Blender wrote them), against the same frames at 1024 and against every plain
Gaussian blur of 0.3-1.0 px, computed here with scipy (reflected borders, linear light): each
default must beat the best of them, as the benchmark set measures (docs/benchmarks.md)."""

from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from bary_comp import filters
from tests.imagefiles import read_file

CYCLES = Path(__file__).resolve().parents[1] / "data" / "cycles"
FRAMES = range(1, 9)
SIGMAS_PX = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)


@pytest.fixture(scope="module")
def frames():
    def sequence(folder: str, stem: str) -> list[np.ndarray]:
        return [read_file(CYCLES / folder / f"{stem}.{f:04d}.exr") for f in FRAMES]

    w, ref = sequence("W16", "w"), sequence("W1024", "w")
    t0, t1 = sequence("T0", "t0"), sequence("T1", "t1")
    # the composite takes W only where the paintings differ, and clamped to [0, 1]
    masks = [np.abs(a - b) > 1e-6 for a, b in zip(t0, t1)]
    return w, [np.clip(r, 0.0, 1.0).astype(np.float64) for r in ref], masks


def psnr(ws, refs, masks) -> float:
    se = n = 0.0
    for w, ref, m in zip(ws, refs, masks):
        d = (np.clip(w, 0.0, 1.0).astype(np.float64) - ref)[m]
        se, n = se + float(d @ d), n + d.size
    return 10.0 * np.log10(n / se)


def best_gaussian(frames) -> float:
    w, refs, masks = frames
    return max(
        psnr([ndimage.gaussian_filter(x.astype(np.float64), (s, s, 0), mode="reflect") for x in w], refs, masks)
        for s in SIGMAS_PX
    )


@pytest.mark.parametrize("method", ["oidn", "bilateral", "guided", "nlmeans", "tv", "wavelet"])
def test_each_default_beats_the_best_plain_gaussian_on_blenders_frames(frames, method):
    w, refs, masks = frames
    chain = filters.parse(f"denoise=method={method}")
    raw, gaussian = psnr(w, refs, masks), best_gaussian(frames)
    denoised = psnr([chain(x) for x in w], refs, masks)
    assert gaussian > raw + 3.0  # the frames are noisy enough for the comparison to mean something
    assert denoised > gaussian, (method, denoised, gaussian)


def test_denoise_temporal_after_oidn_comes_closer_to_the_1024_sample_composite(tmp_path):
    """Cycles' animated seed (the frames' noise changes every frame): through the pipeline, the
    composite with ``denoise,denoise_temporal`` is nearer the composite of the 1024-sample W than
    with ``denoise`` alone."""
    from bary_comp import render

    def composite(w: str, chain: str) -> list[np.ndarray]:
        out = tmp_path / f"{w}-{chain}"
        render(
            str(CYCLES / "T0"),
            str(CYCLES / "T1"),
            str(CYCLES / w),
            str(out / "c.####.exr"),
            chain=filters.parse(chain) if chain else None,
        )
        return [read_file(out / f"c.{f:04d}.exr").astype(np.float64) for f in FRAMES]

    def psnr_to(ref, got) -> float:
        se = sum(float(((g - r) ** 2).sum()) for g, r in zip(got, ref))
        return 10.0 * np.log10(sum(r.size for r in ref) / se)

    ref = composite("W1024", "")
    spatial = psnr_to(ref, composite("W16", "denoise"))
    temporal = psnr_to(ref, composite("W16", "denoise,denoise_temporal"))
    assert temporal > spatial + 0.03, (temporal, spatial)
