"""Laws of the denoise filters: identity, constancy, the range of the input, noise removed,
edges of the painting kept where a Gaussian of the same noise reduction loses them, no ghosts."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp import filters as F
from bary_comp.filters import FilterError, FrameContext
from bary_comp.filters.denoise import noise_sigma
from tests.filters import references as ref
from tests.filters.helpers import smooth

METHODS = ("guided", "bilateral", "nlmeans", "tv", "wavelet")
H, W = 40, 48


def step_scene(rng, sigma=0.06, c=3, width=W, *, path_traced=False):
    """A clean step edge (0.2 | 0.8, display values) down the middle and its noisy copy:
    Gaussian noise of display values, or (``path_traced``) a path tracer's noise, the mean of
    8 exponential samples of the pixel's linear value (mean 0 in linear light, heavy-tailed)."""
    clean = np.where(np.arange(width) < width // 2, 0.2, 0.8).astype(np.float32)
    clean = np.broadcast_to(clean[None, :, None], (H, width, c)).copy()
    if path_traced:
        lin = ref.srgb_decode(clean) * rng.exponential(1.0, (8, *clean.shape)).mean(axis=0)
        return clean, ref.srgb_encode(lin).astype(np.float32)
    noisy = (clean + sigma * rng.standard_normal(clean.shape)).astype(np.float32)
    return clean, noisy


DISPLAY = FrameContext(blend_space="display")


def guides(painting):
    return FrameContext(blend_space="display", guides={"t1": painting, "t0": 0.5 * painting})


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("blend_space", ["linear", "display"])
def test_strength_zero_returns_w_unchanged(method, blend_space, rng):
    _, noisy = step_scene(rng)
    out = F.Denoise(strength=0.0, method=method, guide="t1")(noisy, FrameContext(blend_space=blend_space))
    np.testing.assert_array_equal(out, noisy)


def test_temporal_identities(rng):
    _, noisy = step_scene(rng)
    nbs = FrameContext(neighbours={-1: noisy[::-1].copy(), 0: noisy, 1: noisy[:, ::-1].copy()})
    np.testing.assert_array_equal(F.DenoiseTemporal(strength=0.0)(noisy, nbs), noisy)
    np.testing.assert_array_equal(F.DenoiseTemporal(radius_frames=0)(noisy, nbs), noisy)
    # Without neighbours (a one-frame sequence) there is nothing to average.
    np.testing.assert_array_equal(F.DenoiseTemporal()(noisy, FrameContext()), noisy)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("value", [0.0, 0.37, 1.0])
def test_a_constant_w_stays_constant(method, value):
    w = np.full((H, W, 3), value, np.float32)
    # noise_value and edge_value given, so that every method does work on it.
    f = F.Denoise(method=method, noise_value=0.05, edge_value=0.1, guide="w")
    np.testing.assert_array_equal(f(w, DISPLAY), w)
    np.testing.assert_array_equal(f(w), w)


def test_temporal_constant_sequence_stays_constant():
    w = np.full((H, W, 1), 0.42, np.float32)
    ctx = FrameContext(neighbours={o: w for o in (-2, -1, 0, 1, 2)})
    np.testing.assert_array_equal(F.DenoiseTemporal(noise_value=0.1)(w, ctx), w)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("blend_space", ["linear", "display"])
def test_never_leaves_the_range_of_the_input(method, seed, blend_space):
    rng = np.random.default_rng(seed)
    w = smooth(rng, H, W, 3) + 0.1 * rng.standard_normal((H, W, 3)).astype(np.float32)
    painting = smooth(rng, H, W, 3)
    ctx = FrameContext(blend_space=blend_space, guides={"t1": painting, "t0": painting})
    for guide in ("w", "t1"):
        out = F.Denoise(method=method, guide=guide, strength=2.0)(w, ctx)
        assert (out.min(axis=(0, 1)) >= w.min(axis=(0, 1))).all()
        assert (out.max(axis=(0, 1)) <= w.max(axis=(0, 1))).all()


def test_temporal_never_leaves_the_range_of_its_window(rng):
    frames = [smooth(rng, H, W, 3) + 0.1 * rng.standard_normal((H, W, 3)).astype(np.float32) for _ in range(5)]
    ctx = FrameContext(neighbours={o: frames[o + 2] for o in range(-2, 3)})
    out = F.DenoiseTemporal(strength=3.0)(frames[2], ctx)
    lo = np.min([f.min(axis=(0, 1)) for f in frames], axis=0)
    hi = np.max([f.max(axis=(0, 1)) for f in frames], axis=0)
    assert (out.min(axis=(0, 1)) >= lo).all() and (out.max(axis=(0, 1)) <= hi).all()


@pytest.mark.parametrize("method", ("oidn", *METHODS))
def test_every_method_removes_noise(method, rng):
    clean, noisy = step_scene(rng, path_traced=True)
    out = F.Denoise(method=method, guide="t1")(noisy, guides(clean))
    assert np.sqrt(np.mean((out - clean) ** 2)) < 0.6 * np.sqrt(np.mean((noisy - clean) ** 2))


def edge_and_flat_errors(out, clean):
    """RMS error next to the edge (2 columns each side) and in the flat parts (16 px away)."""
    err = (out - clean) ** 2
    width = err.shape[1]
    mid = width // 2
    near = err[:, mid - 2 : mid + 2]
    flat = np.concatenate([err[:, 4 : mid - 16], err[:, mid + 16 : width - 4]], axis=1)
    return float(np.sqrt(near.mean())), float(np.sqrt(flat.mean()))


@pytest.mark.parametrize("method", ["guided", "bilateral"])
def test_guided_by_the_painting_keeps_its_edge_sharper_than_an_equal_gaussian(method, rng):
    """W's edge lies on an edge of the painting: guided by T1, the denoiser keeps it; a Gaussian
    that removes as much noise from the flat parts blurs it."""
    clean, noisy = step_scene(rng, width=112, path_traced=True)
    out = F.Denoise(method=method, guide="t1")(noisy, guides(clean))
    edge_err, flat_err = edge_and_flat_errors(out, clean)
    # The smallest Gaussian (display-encoded values, as the denoiser's) that removes as much
    # noise from the flat parts; the largest tried when none does (blurring more only widens
    # the edge).
    for sigma in np.arange(0.2, 5.0, 0.05):
        g = F.Blur(sigma_px=float(sigma))(noisy, DISPLAY)
        g_edge, g_flat = edge_and_flat_errors(g, clean)
        if g_flat <= flat_err:
            break
    # Sharper by a margin (bilateral: by a third; guided, whose level is set high for the
    # heavy tails of a path tracer's noise: by a tenth). W's own linear mean is kept above the
    # scale of the noise, and brings back a little of the noise's lowest frequencies there.
    assert edge_err < (0.7 if method == "bilateral" else 0.9) * g_edge, (edge_err, g_edge, sigma)


def test_noise_estimate_of_white_noise(rng):
    for sigma in (0.01, 0.05, 0.2):
        x = (0.5 + sigma * rng.standard_normal((200, 300, 3))).astype(np.float32)
        assert abs(noise_sigma(x) - sigma) < 0.05 * sigma
    assert noise_sigma(np.full((1, 5, 3), 0.5, np.float32)) == 0.0


def test_a_missing_guide_is_a_filter_error(rng):
    _, noisy = step_scene(rng)
    with pytest.raises(FilterError, match=r"denoise: guide=t0 needs"):
        F.Denoise(method="guided", guide="t0")(noisy)
    with pytest.raises(FilterError, match="must be a float H x W x C image"):
        F.Denoise(method="bilateral", guide="t1")(noisy, FrameContext(guides={"t1": np.zeros((3, 3, 3), np.float32)}))


def test_temporal_averages_a_static_noisy_sequence(rng):
    clean = smooth(rng, H, W, 3)
    frames = {o: (clean + 0.03 * rng.standard_normal(clean.shape)).astype(np.float32) for o in range(-2, 3)}
    out = F.DenoiseTemporal()(frames[0], FrameContext(neighbours=frames))
    assert np.sqrt(np.mean((out - clean) ** 2)) < 0.7 * np.sqrt(np.mean((frames[0] - clean) ** 2))


def test_temporal_follows_motion_and_leaves_what_does_not_match(rng):
    """A pattern moving 2 px a frame is averaged along the flow (no ghost of it); a neighbour
    that shows something else entirely is left out."""
    base = smooth(rng, H, W + 20, 3, sigma=2.0)
    frames = {
        o: (base[:, 10 + 2 * o : 10 + 2 * o + W] + 0.02 * rng.standard_normal((H, W, 3))).astype(np.float32)
        for o in (-1, 0, 1)
    }
    clean = base[:, 10 : 10 + W]
    moved = F.DenoiseTemporal(radius_frames=1)(frames[0], FrameContext(neighbours=frames))
    still = F.DenoiseTemporal(radius_frames=1, motion="none", strength=4.0)(frames[0], FrameContext(neighbours=frames))
    inner = (slice(4, -4), slice(6, -6))
    err = lambda x: np.sqrt(np.mean((x[inner] - clean[inner]) ** 2))  # noqa: E731
    assert err(moved) < 0.85 * err(frames[0])
    assert err(moved) < err(still)
    other = {-1: frames[0] + 0.5, 0: frames[0], 1: frames[0] - 0.5}
    out = F.DenoiseTemporal(radius_frames=1, motion="none")(frames[0], FrameContext(neighbours=other))
    assert np.abs(out - frames[0]).max() < 1e-6


def test_temporal_rejects_a_neighbour_of_the_wrong_shape(rng):
    w = smooth(rng, H, W, 3)
    with pytest.raises(FilterError, match=r"denoise_temporal: neighbour \+1"):
        F.DenoiseTemporal()(w, FrameContext(neighbours={0: w, 1: w[:, :, :1]}))


def after_a_spatial_denoiser(rng, same_noise: bool):
    """A static scene as ``denoise`` leaves it: the clean picture plus a small residual error
    (0.004), the same in every frame (fixed seed) or not (animated seed); the raw W's noise
    (0.05) is what the pipeline gives as the ``w`` guide."""
    clean = smooth(rng, H, W, 3)
    residual = [0.004 * rng.standard_normal(clean.shape).astype(np.float32) for _ in range(3)]
    frames = {o: clean + residual[0 if same_noise else o + 1] for o in (-1, 0, 1)}
    raw = clean + 0.05 * rng.standard_normal(clean.shape).astype(np.float32)
    return clean, frames, FrameContext(blend_space="display", guides={"w": raw}, neighbours=frames)


def test_temporal_after_a_spatial_denoiser_averages_what_is_left(rng):
    clean, frames, ctx = after_a_spatial_denoiser(rng, same_noise=False)
    out = F.DenoiseTemporal()(frames[0], ctx)
    # Three frames of independent residual: the error falls by about 1/sqrt(3) where kept.
    assert np.sqrt(np.mean((out - clean) ** 2)) < 0.8 * np.sqrt(np.mean((frames[0] - clean) ** 2))


def test_temporal_with_the_same_noise_in_every_frame_stays_near_the_frame(rng):
    clean, frames, ctx = after_a_spatial_denoiser(rng, same_noise=True)
    out = F.DenoiseTemporal()(frames[0], ctx)
    # Nothing to average: the result moves by less than the residual itself, and no closer to
    # clean than the frame by more than the clamp allows.
    assert np.abs(out - frames[0]).max() < 0.004 * 4
    err = lambda x: np.sqrt(np.mean((x - clean) ** 2))  # noqa: E731
    assert 0.85 * err(frames[0]) < err(out) <= err(frames[0]) * 1.01


def test_temporal_leaves_a_change_of_the_light_alone(rng):
    clean, frames, ctx = after_a_spatial_denoiser(rng, same_noise=False)
    lit = {-1: frames[-1] + 0.2, 0: frames[0], 1: frames[1] * 0.6}
    out = F.DenoiseTemporal()(frames[0], FrameContext(blend_space="display", guides=ctx.guides, neighbours=lit))
    np.testing.assert_allclose(out, frames[0], rtol=0, atol=1e-6)
