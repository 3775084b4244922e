"""``denoise_temporal`` after a spatial denoiser, with the raw W of every frame (as the pipeline
gives them): a fixed seed (the same noise in every frame) leaves the spatial result as it is,
an animated seed over a still picture is averaged, a change of the light is not averaged in.

The spatial denoiser is a Gaussian blur computed here with scipy (an independent stand-in for
OIDN: it leaves a residual of the raw noise, as OIDN does); values are display-encoded
(``blend_space="display"``), so what the filter sees is what the test computes."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from bary_comp import filters as F
from bary_comp.filters import FrameContext
from tests.filters.anchors import random_inputs, render
from tests.filters.helpers import smooth

H, W = 64, 80
NOISE = 0.05


def picture(rng) -> np.ndarray:
    """Smooth at the scale of the blur: the spatial result's error is mostly residual noise."""
    return smooth(rng, H, W, 3, sigma=8.0)


def spatial(raw: np.ndarray) -> np.ndarray:
    return ndimage.gaussian_filter(raw, sigma=(1.5, 1.5, 0), mode="reflect").astype(np.float32)


def sequence(clean: dict[int, np.ndarray], noise: dict[int, np.ndarray]) -> tuple[dict, FrameContext]:
    """Raw frames ``clean + noise`` and their spatial results, as the context of frame 0."""
    raw = {o: (clean[o] + noise[o]).astype(np.float32) for o in clean}
    den = {o: spatial(raw[o]) for o in raw}
    ctx = FrameContext(
        blend_space="display",
        guides={"w": raw[0]},
        neighbours=den,
        neighbour_guides={o: {"w": raw[o]} for o in raw},
    )
    return den, ctx


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x, dtype=np.float64))))


def white(rng, shape) -> np.ndarray:
    return (NOISE * rng.standard_normal(shape)).astype(np.float32)


def test_the_same_noise_in_every_frame_gives_the_spatial_result(rng):
    """A fixed seed: every frame has the same noise; the light changes a little from frame to
    frame. Averaging could only bring in the change: the result is the spatial one."""
    base = picture(rng)
    n = white(rng, base.shape)
    clean = {o: base * np.float32(1 + 0.03 * o) for o in (-1, 0, 1)}
    den, ctx = sequence(clean, {o: n for o in clean})
    out = F.DenoiseTemporal()(den[0], ctx)
    np.testing.assert_array_equal(out, den[0])
    # The same frames with the noise drawn anew in each are averaged: the test above can fail.
    den_a, ctx_a = sequence(clean, {o: white(rng, base.shape) for o in clean})
    assert np.abs(F.DenoiseTemporal()(den_a[0], ctx_a) - den_a[0]).max() > 1e-3


def test_independent_noise_over_a_still_picture_is_averaged(rng):
    """An animated seed: the spatial results' residual errors are independent from frame to
    frame; three frames of them average to a lower error."""
    clean = picture(rng)
    den, ctx = sequence({o: clean for o in (-1, 0, 1)}, {o: white(rng, clean.shape) for o in (-1, 0, 1)})
    out = F.DenoiseTemporal()(den[0], ctx)
    inner = (slice(6, -6), slice(6, -6))
    assert rms((out - clean)[inner]) < 0.8 * rms((den[0] - clean)[inner])


def test_a_sudden_change_of_the_light_is_not_averaged_in(rng):
    """In the neighbours the left half of the picture is lit 0.2 brighter; the right half is
    the same. The left half keeps the current frame's light (a plain mean would move it by
    0.13); the right half is still averaged."""
    clean = picture(rng)
    lit = clean.copy()
    lit[:, : W // 2] += 0.2
    den, ctx = sequence({-1: lit, 0: clean, 1: lit}, {o: white(rng, clean.shape) for o in (-1, 0, 1)})
    out = F.DenoiseTemporal()(den[0], ctx)
    left, right = (slice(6, -6), slice(4, W // 2 - 8)), (slice(6, -6), slice(W // 2 + 8, -6))
    assert abs(float(np.mean((out - den[0])[left]))) < 0.005
    assert rms((out - clean)[left]) < 1.05 * rms((den[0] - clean)[left])
    assert rms((out - clean)[right]) < 0.85 * rms((den[0] - clean)[right])


def test_a_neighbour_without_its_raw_w_uses_the_similarity_test(rng):
    """Without a neighbour's raw W (a context built by hand) the neighbour is weighed by its
    squared difference, as on raw W: a static sequence is still averaged."""
    clean = picture(rng)
    den, ctx = sequence({o: clean for o in (-1, 0, 1)}, {o: white(rng, clean.shape) for o in (-1, 0, 1)})
    hand = FrameContext(blend_space="display", guides=ctx.guides, neighbours=den)
    out = F.DenoiseTemporal()(den[0], hand)
    assert rms(out - clean) < rms(den[0] - clean)


def test_nonfinite_samples_are_left_out(rng):
    clean = picture(rng)
    den, ctx = sequence({o: clean for o in (-1, 0, 1)}, {o: white(rng, clean.shape) for o in (-1, 0, 1)})
    den[1][10:14, 20:24] = np.nan
    den[-1][30, 40, 1] = np.inf
    ctx.neighbour_guides[1]["w"][5, 5, 0] = np.nan  # and in a raw W
    ctx.guides["w"][7, 9, 2] = -np.inf
    out = F.DenoiseTemporal()(den[0], ctx)
    assert np.isfinite(out).all()
    # Where a neighbour is not finite only the other one counts: still within the frames' range.
    lo = np.min([d[np.isfinite(d)].min() for d in den.values()])
    hi = np.max([d[np.isfinite(d)].max() for d in den.values()])
    assert lo <= out.min() and out.max() <= hi


def test_a_moving_picture_is_averaged_along_the_flow(rng):
    """The picture moves 2 px a frame (the noise, a renderer's, does not follow it): the
    neighbours are warped onto the current frame and averaged."""
    wide = smooth(rng, H, W + 20, 3, sigma=8.0)
    clean = {o: wide[:, 10 + 2 * o : 10 + 2 * o + W] for o in (-1, 0, 1)}
    den, ctx = sequence(clean, {o: white(rng, clean[0].shape) for o in (-1, 0, 1)})
    out = F.DenoiseTemporal()(den[0], ctx)
    inner = (slice(6, -6), slice(8, -8))
    assert rms((out - clean[0])[inner]) < 0.85 * rms((den[0] - clean[0])[inner])


def noisy_sequence(root, rng, *, same_noise: bool) -> None:
    """Five frames of a W whose light brightens by 2% a frame, with the same noise in every
    frame or noise drawn anew in each."""
    base = smooth(rng, 40, 48, 3, sigma=6.0)
    noise = white(rng, base.shape)
    w = {}
    for f in range(1, 6):
        n = noise if same_noise else white(rng, base.shape)
        w[f] = np.clip(base * np.float32(1 + 0.02 * f) + n, 0.0, 1.0).astype(np.float32)
    random_inputs(root, np.random.default_rng(5), frames=range(1, 6), size=(40, 48), w=w)


def test_through_the_pipeline_the_same_noise_gives_the_spatial_result(tmp_path):
    """The pipeline gives the temporal stage every frame's raw W: with the same noise in every
    frame the chain renders what its spatial denoiser alone renders; with new noise in every
    frame it does not."""
    spatial_chain = f"denoise=method=tv:noise_value={NOISE}"
    for same in (True, False):
        root = tmp_path / ("fixed" if same else "animated")
        noisy_sequence(root, np.random.default_rng(2301), same_noise=same)
        alone = render(root, "-w", spatial_chain)
        (root / "out").rename(root / "alone")
        both = render(root, "-w", f"{spatial_chain},denoise_temporal")
        worst = max(float(np.abs(both[f] - alone[f]).max()) for f in alone)
        if same:
            assert worst == 0.0, worst
        else:
            assert worst > 1e-3, worst
