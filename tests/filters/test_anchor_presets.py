"""Anchors of the four presets: composites rendered through the CLI with ``--preset``, equal
to numpy's evaluation of their documented chains (pointillist's blue noise by its laws)."""

import numpy as np
import pytest

from . import references as ref
from .anchors import assert_composite, random_inputs, render, write_inputs

CHAINS = {
    "greenish": lambda w: ref.hue_oklch(w, 60.0),
    "vivid": lambda w: ref.saturation_oklch(ref.hue_oklch(w, 20.0), 1.8),
    "soft": lambda w: ref.gaussian_blur(w, 12.0, 120),
}


@pytest.mark.parametrize("name", sorted(CHAINS))
def test_preset_composite(tmp_path, name):
    stored = random_inputs(tmp_path, np.random.default_rng(1661), size=(20, 24))
    got = render(tmp_path, "--preset", name)
    assert_composite(got, stored, 1, CHAINS[name](stored["W"][1]))


def test_pointillist(tmp_path):
    # saturation=factor=1.3, then blue-noise dither in 4 px cells at 2 levels. On a flat W
    # every cell holds the same saturated value v; the 64 x 64 cells then take every mask
    # threshold (r + 0.5) / 4096 once, so exactly #{r : (r + 0.5) / 4096 >= 1 - v} cells per
    # channel are on, each a constant 4 x 4 block.
    rng = np.random.default_rng(1662)
    size = (256, 256)
    colour = np.array([0.55, 0.25, 0.1])
    t0 = {1: (rng.random((*size, 3)) * 0.7).astype(np.float32)}
    t1 = {1: (0.8 + rng.random((*size, 3)) * 0.7).astype(np.float32)}
    stored = write_inputs(tmp_path, t0, t1, {1: np.tile(colour, (*size, 1)).astype(np.float32)})
    got = render(tmp_path, "--preset", "pointillist")
    v = np.clip(ref.srgb_encode(ref.saturation_oklch(stored["W"][1][0, 0], 1.3)), 0, 1)
    thresholds = (np.arange(4096) + 0.5) / 4096
    assert np.abs(thresholds[:, None] - (1 - v)).min() > 1e-5  # no rounding-sized ties
    on_cells = (thresholds[:, None] >= 1 - v).sum(axis=0)
    w = (got[1] - stored["T0"][1]) / (stored["T1"][1] - stored["T0"][1])
    np.testing.assert_allclose(w, np.rint(w), atol=1e-4)
    w = np.rint(w)
    cells = w.reshape(64, 4, 64, 4, 3)
    assert (cells == cells[:, :1, :, :1]).all()  # constant 4 x 4 dots
    assert list(cells[:, 0, :, 0].sum(axis=(0, 1))) == list(on_cells)
    assert on_cells.min() > 0 and on_cells.max() < 4096
