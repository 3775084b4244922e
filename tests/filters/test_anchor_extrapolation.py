"""Anchors of HDR and extrapolating composites: HDR T0/T1 (up to 20), W below 0 and above 1
(stored, or pushed there by a filter), with and without ``--no-clamp-w``, against numpy.
The weights are spread over [-0.6, 2.2], so swapping T0 and T1 can never pass."""

import numpy as np
import pytest

from . import references as ref
from .anchors import assert_composite, linear_from_display, render, smooth_weights, write_inputs

SIZE = (12, 16)


def hdr_inputs(root, seed):
    rng = np.random.default_rng(seed)
    t0 = {1: (rng.random((*SIZE, 3)) * 4).astype(np.float32)}
    t1 = {1: (5 + rng.random((*SIZE, 3)) * 15).astype(np.float32)}
    w = {1: smooth_weights(rng, *SIZE, lo=-0.6, hi=2.2)}
    return write_inputs(root, t0, t1, w)


@pytest.mark.parametrize("clamp", [True, False])
def test_stored_hdr_weights(tmp_path, clamp):
    stored = hdr_inputs(tmp_path, 1671)
    assert stored["W"][1].min() < 0 and stored["W"][1].max() > 1
    got = render(tmp_path, *([] if clamp else ["--no-clamp-w"]))
    assert_composite(got, stored, 1, stored["W"][1], clamp=clamp)


@pytest.mark.parametrize(
    "chain,reference",
    [
        # The display curves see the odd-symmetric extension of sRGB beyond [0, 1].
        ("levels=in_black=0.1:in_white=0.9:gamma=1.3", linear_from_display(lambda d: ref.levels(d, 0.1, 0.9, 1.3))),
        ("contrast=factor=2.5:pivot=0.3", linear_from_display(lambda d: ref.contrast(d, 2.5, 0.3))),
        ("blur=sigma_px=1.5", lambda w: ref.gaussian_blur(w, 1.5, 6)),
        ("invert", lambda w: 1.0 - w),
        ("hue=shift_deg=70", lambda w: ref.hue_oklch(w, 70.0)),
    ],
    ids=["levels", "contrast", "blur", "invert", "hue"],
)
def test_filtered_hdr_weights_extrapolate(tmp_path, chain, reference):
    stored = hdr_inputs(tmp_path, 1672)
    got = render(tmp_path, "-w", chain, "--no-clamp-w")
    assert_composite(got, stored, 1, reference(stored["W"][1]), clamp=False)


def test_a_filter_pushing_w_out_of_range_is_clamped_by_default(tmp_path):
    rng = np.random.default_rng(1673)
    t0 = {1: (rng.random((*SIZE, 3)) * 4).astype(np.float32)}
    t1 = {1: (5 + rng.random((*SIZE, 3)) * 15).astype(np.float32)}
    stored = write_inputs(tmp_path, t0, t1, {1: smooth_weights(rng, *SIZE)})
    w_ref = linear_from_display(lambda d: ref.contrast(d, 4.0))(stored["W"][1])
    assert (w_ref < 0).any() and (w_ref > 1).any()
    assert_composite(render(tmp_path, "-w", "contrast=factor=4"), stored, 1, w_ref, clamp=True)


def test_extrapolation_in_the_display_blend_space(tmp_path):
    stored = hdr_inputs(tmp_path, 1674)
    got = render(tmp_path, "--no-clamp-w", "--blend-space", "display")
    t0, t1, w = (ref.srgb_encode(stored[k][1]) for k in ("T0", "T1", "W"))
    want = ref.srgb_decode(ref.blend(t0, t1, w, clamp=False))
    assert np.abs(got[1] - want).max() <= 1e-5 * np.abs(want).max()
