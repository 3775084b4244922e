"""Anchors of the tone curves: composites rendered through the CLI with one tone filter,
equal to numpy's evaluation of the documented curve and of the blend (to float32 rounding)."""

import numpy as np
import pytest

from . import references as ref
from .anchors import assert_composite, linear_from_display, random_inputs, render

# (filtergraph, reference on display-encoded values, or on the blend-space values for the
# filters that work there)
DISPLAY_CURVES = [
    (
        "levels=in_black=0.1:in_white=0.8:gamma=1.4:out_black=0.05:out_white=0.9",
        lambda d: ref.levels(d, 0.1, 0.8, 1.4, 0.05, 0.9),
    ),
    ("levels=in_black=0.3:in_white=0.6", lambda d: ref.levels(d, 0.3, 0.6)),
    ("gamma=gamma=2.2", lambda d: ref.gamma(d, 2.2)),
    ("gamma=gamma=0.45", lambda d: ref.gamma(d, 0.45)),
    ("contrast=factor=1.8:pivot=0.4", lambda d: ref.contrast(d, 1.8, 0.4)),
    ("contrast=factor=0.3", lambda d: ref.contrast(d, 0.3)),
    ("posterize=bands=5:softness=0.2", lambda d: ref.posterize(d, 5, 0.2)),
    ("posterize=bands=3", lambda d: ref.posterize(d, 3, 0.0)),
    ("ramp=stops=0.0/0.3/0.7/1.0:values=0.0/0.1/0.9/1.0", lambda d: ref.ramp(d, (0, 0.3, 0.7, 1), (0, 0.1, 0.9, 1))),
    (
        "ramp=stops=0.2/0.5/0.5/0.9:values=0.9/0.4/0.8/0.1",
        lambda d: ref.ramp(d, (0.2, 0.5, 0.5, 0.9), (0.9, 0.4, 0.8, 0.1)),
    ),
]
BLEND_SPACE_CURVES = [
    ("invert", lambda w: 1.0 - w),
    ("clamp=lo=0.2:hi=0.7", lambda w: np.clip(w, 0.2, 0.7)),
]


@pytest.mark.parametrize("chain,curve", DISPLAY_CURVES, ids=[c for c, _ in DISPLAY_CURVES])
def test_display_curve_composite(tmp_path, chain, curve):
    stored = random_inputs(tmp_path, np.random.default_rng(1601))
    got = render(tmp_path, "-w", chain)
    assert_composite(got, stored, 1, linear_from_display(curve)(stored["W"][1]))


@pytest.mark.parametrize("chain,curve", BLEND_SPACE_CURVES, ids=[c for c, _ in BLEND_SPACE_CURVES])
def test_blend_space_curve_composite(tmp_path, chain, curve):
    stored = random_inputs(tmp_path, np.random.default_rng(1602))
    got = render(tmp_path, "-w", chain)
    assert_composite(got, stored, 1, curve(stored["W"][1]))


@pytest.mark.parametrize(
    "chain,curve", [DISPLAY_CURVES[0], DISPLAY_CURVES[6], BLEND_SPACE_CURVES[0]], ids=["levels", "posterize", "invert"]
)
def test_curve_in_the_display_blend_space(tmp_path, chain, curve):
    # The display blend: T0, T1 and W are sRGB-encoded, the curve sees W as it is, the blend
    # mixes encoded values and the EXR output is decoded back to linear.
    stored = random_inputs(tmp_path, np.random.default_rng(1603))
    got = render(tmp_path, "-w", chain, "--blend-space", "display")
    t0, t1, w = (ref.srgb_encode(stored[k][1]) for k in ("T0", "T1", "W"))
    want = ref.srgb_decode(ref.blend(t0, t1, curve(w)))
    assert np.abs(got[1] - want).max() <= 2e-5 * np.abs(want).max()


def test_chain_of_curves_composes_in_order(tmp_path):
    stored = random_inputs(tmp_path, np.random.default_rng(1604))
    got = render(tmp_path, "-w", "gamma=gamma=1.7,contrast=factor=1.5:pivot=0.45,invert")
    d = ref.contrast(ref.gamma(ref.srgb_encode(stored["W"][1]), 1.7), 1.5, 0.45)
    assert_composite(got, stored, 1, 1.0 - ref.srgb_decode(d))
