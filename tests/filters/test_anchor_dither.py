"""Anchors of the dither: composites rendered through the CLI, equal to numpy's ordered
dither with the written-out 8x8 Bayer matrix, a raster-order error-diffusion loop and the
documented random thresholds; the blue-noise mask (void-and-cluster) is pinned by its laws."""

import numpy as np
import pytest

from . import references as ref
from .anchors import assert_composite, random_inputs, render, write_inputs

SIZE = (20, 24)


def dithered_w(w_linear, quantise, *, dot_px=1, luma=False):
    """The reference W: sRGB-encoded, clipped to [0, 1], optionally the luma, cell means,
    quantised, spread over the cells and decoded (the documented order)."""
    h, wd = w_linear.shape[:2]
    v = np.clip(ref.srgb_encode(w_linear), 0, 1)
    if luma:
        v = (v @ ref.LUMA_709)[..., None]
    g = ref.cell_means(v, dot_px)
    q = ref.cell_spread(quantise(g), dot_px, h, wd)
    return ref.srgb_decode(np.repeat(q, 3, axis=2) if luma else q)


CASES = [
    ("dither", {}, lambda g: ref.ordered_dither(g, 2, ref.bayer_thresholds(*g.shape[:2]))),
    (
        "dither=method=bayer:levels=4:dot_px=3",
        {"dot_px": 3},
        lambda g: ref.ordered_dither(g, 4, ref.bayer_thresholds(*g.shape[:2])),
    ),
    (
        "dither=method=bayer:mode=luma",
        {"luma": True},
        lambda g: ref.ordered_dither(g, 2, ref.bayer_thresholds(*g.shape[:2])),
    ),
    ("dither=method=floyd-steinberg:levels=3", {}, lambda g: ref.error_diffusion(g, 3, ref.FLOYD_STEINBERG)),
    ("dither=method=atkinson", {}, lambda g: ref.error_diffusion(g, 2, ref.ATKINSON)),
    (
        "dither=method=floyd-steinberg:dot_px=2:mode=luma",
        {"dot_px": 2, "luma": True},
        lambda g: ref.error_diffusion(g, 2, ref.FLOYD_STEINBERG),
    ),
]


@pytest.mark.parametrize("chain,layout,quantise", CASES, ids=[c for c, _, _ in CASES])
def test_static_dither_composite(tmp_path, chain, layout, quantise):
    stored = random_inputs(tmp_path, np.random.default_rng(1631), size=SIZE)
    got = render(tmp_path, "-w", chain)
    assert_composite(got, stored, 1, dithered_w(stored["W"][1], quantise, **layout))


@pytest.mark.parametrize("seed,dot_px", [(0, 1), (7, 2)])
def test_random_dither_composite(tmp_path, seed, dot_px):
    # Documented: thresholds np.random.default_rng([seed, frame]).random((cells_y, cells_x, C),
    # float32), a new draw each frame.
    stored = random_inputs(tmp_path, np.random.default_rng(1632), size=SIZE, frames=(3, 4))
    got = render(tmp_path, "-w", f"dither=method=random:levels=3:seed={seed}:dot_px={dot_px}")
    for frame in (3, 4):

        def quantise(g, frame=frame):
            thr = np.random.default_rng([seed, frame]).random(g.shape, dtype=np.float32)
            return ref.ordered_dither(g, 3, thr.astype(np.float64))

        assert_composite(got, stored, frame, dithered_w(stored["W"][frame], quantise, dot_px=dot_px))


def recovered_weights(got, stored, frame):
    """W as the blend used it, from the composite: (C - T0) / (T1 - T0)."""
    t0, t1 = stored["T0"][frame], stored["T1"][frame]
    return (got[frame] - t0) / (t1 - t0)


@pytest.mark.parametrize("levels", [2, 4])
def test_blue_noise_counts_are_pinned_by_the_mask_ranks(tmp_path, levels):
    # The 64 x 64 mask holds every threshold (r + 0.5) / 4096 exactly once, whatever its shift:
    # on a flat display value v = (k + m / 4096) / n a 64 x 64 frame has exactly m pixels per
    # channel on the upper level k + 1, the rest on k.
    n = levels - 1
    # Channels 0 and 1 alike (their patterns must still differ), channel 2 on the top step.
    ks, ms = np.array([0, 0, n - 1]), np.array([1000, 1000, 3500])
    v = (ks + ms / 4096) / n
    rng = np.random.default_rng(1633)
    t0 = {f: (rng.random((64, 64, 3)) * 0.7).astype(np.float32) for f in (1, 2)}
    t1 = {f: (0.8 + rng.random((64, 64, 3)) * 0.7).astype(np.float32) for f in (1, 2)}
    w = {f: np.tile(ref.srgb_decode(v), (64, 64, 1)).astype(np.float32) for f in (1, 2)}
    stored = write_inputs(tmp_path, t0, t1, w)
    got = render(tmp_path, "-w", f"dither=method=blue-noise:levels={levels}:seed=5")
    patterns = []
    for frame in (1, 2):
        code = ref.srgb_encode(recovered_weights(got, stored, frame)) * n
        np.testing.assert_allclose(code, np.rint(code), atol=1e-3)
        code = np.rint(code)
        for c in range(3):
            assert set(np.unique(code[..., c])) == {ks[c], ks[c] + 1}
            assert np.count_nonzero(code[..., c] == ks[c] + 1) == ms[c], (frame, c)
        patterns.append(code)
    # A pattern shifted per frame and per channel: no two channels nor frames alike.
    on = [p[..., c] == ks[c] + 1 for p in patterns for c in range(3)]
    assert not np.array_equal(on[0], on[1]) and not np.array_equal(on[3], on[4])
    assert not np.array_equal(on[0], on[3]) and not np.array_equal(on[2], on[5])
