"""The classical denoisers' safeguard (bary_comp.filters.denoise_guard), anchored to numpy: the
noise variance and the texture ratio of white Gaussian noise of known deviation, SURE against
the true error of each Gaussian on a known clean image, and the mix law with a Gaussian and a
risk computed here."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bary_comp.filters import denoise_guard as guard

from . import references as ref


def smooth_image(rng, h=96, w=128):
    """Clean ramps and a blob: detail at scales the Gaussians of SURE_PX keep, no texture."""
    yy, xx = np.mgrid[0:h, 0:w] / np.array([h, w])[:, None, None]
    blob = np.exp(-((yy - 0.5) ** 2 + (xx - 0.4) ** 2) / 0.02)
    return np.stack([0.2 + 0.5 * xx, 0.3 + 0.4 * blob, 0.5 * yy + 0.2 * blob], axis=2)


def gauss(x, s):
    """OpenCV's Gaussian as documented: its default radius, borders reflected with the edge sample repeated."""
    return ref.gaussian_blur(x, s, ref.opencv_default_radius(s))


@pytest.mark.parametrize("sigma", [0.01, 0.05, 0.2])
def test_noise_variance_of_white_noise(rng, sigma):
    x = 0.5 + sigma * rng.standard_normal((200, 300, 3))
    assert guard.noise_variance(x) == pytest.approx(sigma**2, rel=0.03)
    assert guard.noise_variance(np.zeros((1, 4, 3))) == 0.0


def test_noise_variance_counts_the_heavy_tail(rng):
    """Fireflies are noise: the mean square counts them, where a median would not."""
    x = 0.5 + 0.02 * rng.standard_normal((200, 300, 3))
    spikes = rng.random(x.shape) < 0.01
    x_ff = np.where(spikes, x + 1.0, x)
    true = float(np.var(x_ff))  # the variance of the noise about the flat image
    assert guard.noise_variance(x_ff) == pytest.approx(true, rel=0.1)


@pytest.mark.parametrize("sigma", [0.01, 0.1])
def test_texture_ratio_of_white_noise_is_one(rng, sigma):
    x = 0.5 + sigma * rng.standard_normal((240, 320, 3))
    assert guard.texture_ratio(x) == pytest.approx(1.0, abs=0.04)
    assert guard.texture_share(guard.texture_ratio(x)) == 0.0


def test_texture_ratio_rises_with_texture_at_two_to_four_px(rng):
    # A bump texture: white noise blurred by 1 px (its detail at 2-4 px), then render noise.
    bumps = gauss(rng.standard_normal((240, 320, 3)), 1.0)
    bumps *= 0.05 / bumps.std()
    x = 0.5 + bumps + 0.02 * rng.standard_normal(bumps.shape)
    assert guard.texture_ratio(x) > guard.TEXTURE_RATIO[1]
    assert guard.texture_share(guard.texture_ratio(x)) == 1.0
    assert guard.texture_ratio(np.full((3, 9, 1), 0.5)) == 1.0


def test_texture_share_law():
    lo, hi = guard.TEXTURE_RATIO
    assert guard.texture_share(lo) == 0.0
    assert guard.texture_share(hi) == 1.0
    assert guard.texture_share(0.5 * (lo + hi)) == pytest.approx(0.5)


def test_centre_weight_is_the_kernels():
    for s in guard.SURE_PX:
        k = ref.gaussian_kernel(s, ref.opencv_default_radius(s))
        assert guard.centre_weight(s) == pytest.approx(float(k[len(k) // 2] ** 2), rel=1e-5)


@pytest.mark.parametrize("sigma", [0.01, 0.04, 0.1])
def test_sure_picks_the_gaussian_of_least_true_error(rng, sigma):
    clean = smooth_image(rng)
    x = clean + sigma * rng.standard_normal(clean.shape)
    true = {s: float(np.mean((gauss(x, s) - clean) ** 2)) for s in guard.SURE_PX}
    s, g = guard.sure_gaussian(x.astype(np.float32), sigma**2)
    np.testing.assert_allclose(g, gauss(x, s), atol=1e-5)
    # SURE is unbiased: its pick's true error is within a few percent of the best one's.
    assert true[s] <= 1.05 * min(true.values()), (s, true)


def test_noise_part_law():
    w, k = guard.WHITE_RATIO, guard.TEXTURE_SLOPE
    assert guard.noise_part(w) == 1.0
    assert guard.noise_part(1.0) == 1.0
    assert guard.noise_part(k) == 0.0
    # Noise n and texture T in the finest detail: ratio^2 = (n^2 w^2 + T^2 k^2) / (n^2 + T^2).
    n2, t2 = 0.7, 0.3
    assert guard.noise_part(np.sqrt((n2 * w * w + t2 * k * k) / (n2 + t2))) == pytest.approx(n2)


def test_guided_level_is_capped_and_lowered_on_texture():
    assert guard.guarded_level("guided", 5.0, 1.0) == guard.LEVEL_CAP["guided"]
    assert guard.guarded_level("guided", 0.2, 1.0) == 0.2
    assert guard.guarded_level("guided", 0.2, 9.0) == pytest.approx(0.2 * guard.LEVEL_WITH_TEXTURE["guided"])
    assert guard.guarded_level("nlmeans", 5.0, 9.0) == 5.0


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    sigma=st.floats(0.005, 0.2),
    method=st.sampled_from(sorted(guard.SHARE)),
    texture=st.booleans(),
)
def test_safeguard_mix_law(seed, sigma, method, texture):
    """``a y + (1 - a) G x``: ``a`` from the texture share and the noise deviation, ``G`` the
    Gaussian of least SURE for the noise variance times the noise part, all computed here."""
    rng = np.random.default_rng(seed)
    clean = smooth_image(rng, 48, 64)
    if texture:
        clean = clean + 0.1 * gauss(rng.standard_normal(clean.shape), 1.0)
    x = (clean + sigma * rng.standard_normal(clean.shape)).astype(np.float32)
    y = rng.random(x.shape).astype(np.float32)
    ratio = guard.texture_ratio(x)
    lo, hi = guard.TEXTURE_RATIO
    t = min(1.0, max(0.0, (ratio - lo) / (hi - lo)))
    noisy, quiet = guard.SHARE_WITH_TEXTURE[method]
    q = min(1.0, max(0.0, (sigma - guard.NOISY_SIGMA[0]) / (guard.NOISY_SIGMA[1] - guard.NOISY_SIGMA[0])))
    a = (1 - t) * guard.SHARE[method] + t * (quiet + q * (noisy - quiet))
    d = (x[0::2, 0::2] - x[0::2, 1::2] - x[1::2, 0::2] + x[1::2, 1::2]).astype(np.float64) / 2
    w2, k2 = guard.WHITE_RATIO**2, guard.TEXTURE_SLOPE**2
    v = float(np.mean(d * d)) * min(1.0, max(0.0, 1 - (ratio**2 - w2) / (k2 - w2)))
    risks = {}
    for s in guard.SURE_PX:
        k = ref.gaussian_kernel(s, ref.opencv_default_radius(s))
        risks[s] = float(np.mean((gauss(x, s) - x) ** 2)) - v + 2 * v * float(k[len(k) // 2] ** 2)
    s = min(risks, key=risks.get)
    got = guard.safeguard(method, x, y, ratio, sigma)
    np.testing.assert_allclose(got, a * y + (1 - a) * gauss(x, s), atol=2e-5)
