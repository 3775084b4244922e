"""Anchors in the display blend space (``--blend-space display``): W reaches the filters
sRGB-encoded, the display-encoded filters work on it as it is, the linear-light ones decode it
first; T0 and T1 are blended encoded and the EXR output is decoded back to linear."""

import numpy as np
import pytest

from . import references as ref
from .anchors import F32_TOL, random_inputs, render

SIZE = (20, 24)

# References on the display-encoded W.
CASES = [
    ("hue=shift_deg=100:space=hsv", lambda d: ref.hue_hsv(d, 100.0)),
    ("saturation=factor=0.5:space=hsv", lambda d: ref.saturation_hsv(d, 0.5)),
    ("blur=sigma_px=1:kind=median", lambda d: ref.median_blur(d, 1)),
    ("blur=sigma_px=2:kind=box", lambda d: ref.srgb_encode(ref.box_blur(ref.srgb_decode(d), 7))),
    (
        "dither=levels=3:dot_px=2",
        lambda d: ref.cell_spread(ref.ordered_dither(ref.cell_means(d, 2), 3, ref.bayer_thresholds(10, 12)), 2, *SIZE),
    ),
    ("grain=strength=0.4:seed=2", lambda d: d * (1 + 0.4 * ref.grain_texture(*SIZE, 1.5, 2, 1))),
    ("clamp=lo=0.3:hi=0.8", lambda d: np.clip(d, 0.3, 0.8)),
]


@pytest.mark.parametrize("chain,reference", CASES, ids=[c for c, _ in CASES])
def test_display_blend_space_composite(tmp_path, chain, reference):
    stored = random_inputs(tmp_path, np.random.default_rng(1681), size=SIZE)
    got = render(tmp_path, "-w", chain, "--blend-space", "display")
    t0, t1, w = (ref.srgb_encode(stored[k][1]) for k in ("T0", "T1", "W"))
    want = ref.srgb_decode(ref.blend(t0, t1, reference(w)))
    err = np.abs(got[1] - want)
    assert err.max() <= F32_TOL * np.abs(want).max(), (err.max(), np.unravel_index(err.argmax(), err.shape))
