"""Anchor of the paper grain: composites rendered through the CLI, equal to numpy's
``v * (1 + strength * g)`` on display-encoded W with the texture ``g`` rebuilt from its
documented definition (seeded noise, two blurred octaves), then the blend."""

import numpy as np
import pytest

from . import references as ref
from .anchors import assert_composite, random_inputs, render

SIZE = (20, 24)


@pytest.mark.parametrize("strength,scale_px,seed", [(0.5, 1.5, 3), (0.2, 0.7, 0), (0.9, 2.0, 4000000000)])
def test_grain_composite(tmp_path, strength, scale_px, seed):
    stored = random_inputs(tmp_path, np.random.default_rng(1641), size=SIZE, frames=(5, 6))
    got = render(tmp_path, "-w", f"grain=strength={strength}:scale_px={scale_px}:seed={seed}")
    for frame in (5, 6):
        g = ref.grain_texture(*SIZE, scale_px, seed, frame)
        d = ref.srgb_encode(stored["W"][frame]) * (1 + strength * g)
        assert_composite(got, stored, frame, ref.srgb_decode(d))
