"""Anchors of hue and saturation: composites rendered through the CLI, equal to numpy's
Oklab/OkLCh (Ottosson's matrices) and the standard library's HSV, then the blend."""

import numpy as np
import pytest

from . import references as ref
from .anchors import assert_composite, linear_from_display, random_inputs, render

CASES = [
    ("hue=shift_deg=45", lambda w: ref.hue_oklch(w, 45.0)),
    ("hue=shift_deg=-80", lambda w: ref.hue_oklch(w, -80.0)),
    ("hue=shift_deg=200:space=hsv", linear_from_display(lambda d: ref.hue_hsv(d, 200.0))),
    ("hue=shift_deg=-30:space=hsv", linear_from_display(lambda d: ref.hue_hsv(d, -30.0))),
    ("saturation=factor=1.7", lambda w: ref.saturation_oklch(w, 1.7)),
    ("saturation=factor=0", lambda w: ref.saturation_oklch(w, 0.0)),
    ("saturation=factor=0.4:space=hsv", linear_from_display(lambda d: ref.saturation_hsv(d, 0.4))),
    ("saturation=factor=2.5:space=hsv", linear_from_display(lambda d: ref.saturation_hsv(d, 2.5))),
]


@pytest.mark.parametrize("chain,reference", CASES, ids=[c for c, _ in CASES])
def test_colour_filter_composite(tmp_path, chain, reference):
    stored = random_inputs(tmp_path, np.random.default_rng(1611))
    got = render(tmp_path, "-w", chain)
    assert_composite(got, stored, 1, reference(stored["W"][1]))


def test_hue_in_the_display_blend_space_rotates_linear_light(tmp_path):
    # Documented: in the display blend space, oklch hue decodes W to linear light first.
    stored = random_inputs(tmp_path, np.random.default_rng(1612))
    got = render(tmp_path, "-w", "hue=shift_deg=120", "--blend-space", "display")
    t0, t1, w = (ref.srgb_encode(stored[k][1]) for k in ("T0", "T1", "W"))
    w_f = ref.srgb_encode(ref.hue_oklch(ref.srgb_decode(w), 120.0))
    want = ref.srgb_decode(ref.blend(t0, t1, w_f))
    assert np.abs(got[1] - want).max() <= 1e-5 * np.abs(want).max()


def test_one_channel_w_is_left_alone(tmp_path):
    stored = random_inputs(tmp_path, np.random.default_rng(1613), w_channels=1)
    got = render(tmp_path, "-w", "hue=shift_deg=90,saturation=factor=3")
    assert_composite(got, stored, 1, stored["W"][1])
