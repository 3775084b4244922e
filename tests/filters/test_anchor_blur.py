"""Anchors of every blur kind: composites rendered through the CLI on a 20 x 24 frame, equal
to a direct numpy convolution (or window median, bilateral sum, guided filter) with the
documented kernel size, truncation and border mode, then the blend."""

import math

import numpy as np
import pytest

from . import references as ref
from .anchors import F32_TOL, assert_composite, linear_from_display, random_inputs, render

SIZE = (20, 24)


def odd_box_width(sigma):
    """Documented: the odd width whose box variance (k^2 - 1) / 12 is closest to sigma^2."""
    return min(range(1, 200, 2), key=lambda k: abs((k * k - 1) / 12 - sigma * sigma))


LINEAR_LIGHT = [
    # Gaussians up to 10 px are truncated at ceil(4 sigma); larger ones are exact (the DCT
    # path), which a kernel of 10 sigma reproduces far under float32 precision.
    ("blur=sigma_px=2", lambda w: ref.gaussian_blur(w, 2.0, 8)),
    ("blur=sigma_px=0.7", lambda w: ref.gaussian_blur(w, 0.7, 3)),
    ("blur=sigma_px=12", lambda w: ref.gaussian_blur(w, 12.0, 120)),
    ("blur=sigma_px=2:kind=box", lambda w: ref.box_blur(w, odd_box_width(2.0))),
    ("blur=sigma_px=3.3:kind=box", lambda w: ref.box_blur(w, odd_box_width(3.3))),
]
DISPLAY = [
    ("blur=sigma_px=1:kind=median", lambda d: ref.median_blur(d, 1)),
    ("blur=sigma_px=2:kind=median", lambda d: ref.median_blur(d, 2)),
    # Windows above 5 px run on 8-bit values (documented).
    ("blur=sigma_px=4:kind=median", lambda d: ref.median_blur(np.rint(np.clip(d, 0, 1) * 255) / 255, 4)),
    ("blur=sigma_px=2:kind=bilateral:sigma_value=0.1", lambda d: ref.bilateral(d, 3, 0.1, 2.0)),
    # Radius round(1.5 sigma) (Python rounds 1.5 to 2), capped at 15 px.
    ("blur=sigma_px=1:kind=bilateral:sigma_value=0.2", lambda d: ref.bilateral(d, 2, 0.2, 1.0)),
    ("blur=sigma_px=20:kind=bilateral:sigma_value=0.3", lambda d: ref.bilateral(d, 15, 0.3, 20.0)),
]


@pytest.mark.parametrize("chain,reference", LINEAR_LIGHT, ids=[c for c, _ in LINEAR_LIGHT])
def test_linear_light_blur_composite(tmp_path, chain, reference):
    stored = random_inputs(tmp_path, np.random.default_rng(1621), size=SIZE)
    got = render(tmp_path, "-w", chain)
    assert_composite(got, stored, 1, reference(stored["W"][1]))


def test_box_width_is_the_documented_one():
    assert [odd_box_width(s) for s in (0.5, 1.0, 2.0, 3.3, 10.0)] == [1, 3, 7, 11, 35]


@pytest.mark.parametrize("chain,reference", DISPLAY, ids=[c for c, _ in DISPLAY])
def test_display_encoded_blur_composite(tmp_path, chain, reference):
    stored = random_inputs(tmp_path, np.random.default_rng(1622), size=SIZE)
    got = render(tmp_path, "-w", chain)
    assert_composite(got, stored, 1, linear_from_display(reference)(stored["W"][1]))


# The guided filter's window variances are differences of float32 box means (OpenCV): they
# lose about four more digits than a plain convolution.
GUIDED_TOL = 5 * F32_TOL


def test_guided_by_w_itself(tmp_path):
    stored = random_inputs(tmp_path, np.random.default_rng(1623), size=SIZE)
    got = render(tmp_path, "-w", "blur=sigma_px=3:kind=guided:eps=0.01")
    d = ref.srgb_encode(stored["W"][1])
    out = np.concatenate(
        [ref.guided_filter(d[..., c : c + 1], d[..., c : c + 1], 3, 0.01, "symmetric") for c in range(3)], axis=2
    )
    assert_composite(got, stored, 1, ref.srgb_decode(out), tol=GUIDED_TOL)


@pytest.mark.parametrize("w_channels", [3, 1])
def test_guided_by_t0(tmp_path, w_channels):
    # Channel by channel when the channel counts match, else guided by T0's Rec.709 luma.
    stored = random_inputs(tmp_path, np.random.default_rng(1624), size=SIZE, w_channels=w_channels)
    got = render(tmp_path, "-w", "blur=sigma_px=2:kind=guided:guide=t0:eps=0.003")
    d = ref.srgb_encode(stored["W"][1])
    g = ref.srgb_encode(stored["T0"][1])
    if w_channels == 1:
        g = (g @ ref.LUMA_709)[..., None]
    out = np.concatenate(
        [ref.guided_filter(g[..., c : c + 1], d[..., c : c + 1], 2, 0.003, "symmetric") for c in range(w_channels)],
        axis=2,
    )
    assert_composite(got, stored, 1, ref.srgb_decode(out), tol=GUIDED_TOL)


def test_gaussian_keeps_the_linear_mean_in_the_display_blend_space(tmp_path):
    # Documented: the Gaussian averages linear light whatever the blend space.
    stored = random_inputs(tmp_path, np.random.default_rng(1625), size=SIZE)
    got = render(tmp_path, "-w", "blur=sigma_px=1.5", "--blend-space", "display")
    t0, t1, w = (ref.srgb_encode(stored[k][1]) for k in ("T0", "T1", "W"))
    w_f = ref.srgb_encode(ref.gaussian_blur(ref.srgb_decode(w), 1.5, math.ceil(6.0)))
    want = ref.srgb_decode(ref.blend(t0, t1, w_f))
    assert np.abs(got[1] - want).max() <= F32_TOL * np.abs(want).max()
