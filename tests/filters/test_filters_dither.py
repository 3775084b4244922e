"""Dither laws: only its levels, local mean kept, determinism, larger dots, kernels."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.filters import Dither, FrameContext, colour
from bary_comp.filters.bluenoise import blue_noise_mask
from bary_comp.filters.dither import KERNELS, bayer_matrix, error_diffuse
from tests.filters.helpers import box_mean, smooth

METHODS = ("bayer", "floyd-steinberg", "atkinson", "blue-noise", "random")


def display_values(out, ctx):
    return colour.to_display(out, ctx)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("levels", [2, 5])
def test_outputs_only_its_levels(method, levels, ctx, rng):
    w = smooth(rng)
    out = Dither(method=method, levels=levels)(w, ctx)
    d = display_values(out, ctx).astype(np.float64) * (levels - 1)
    np.testing.assert_allclose(d, np.rint(d), atol=2e-4)
    assert d.min() >= -1e-4 and d.max() <= levels - 1 + 1e-4
    assert len(np.unique(np.rint(d))) >= 2


@pytest.mark.parametrize(
    "method,tol",
    [("bayer", 0.03), ("floyd-steinberg", 0.03), ("atkinson", 0.06), ("blue-noise", 0.03), ("random", 0.08)],
)
@pytest.mark.parametrize("dot_px", [1, 2])
def test_keeps_local_mean(method, tol, dot_px):
    ctx = FrameContext(blend_space="display")
    y, x = np.mgrid[0:64, 0:96].astype(np.float32)
    w = np.stack([0.15 + 0.7 * x / 95, 0.2 + 0.6 * y / 63, 0.5 + 0.3 * np.sin(x / 9)], axis=2).astype(np.float32)
    out = Dither(method=method, dot_px=dot_px)(w, ctx)
    k = 16
    err = np.abs(box_mean(out, k) - box_mean(w, k))[k:-k, k:-k]
    assert err.mean() < tol, err.mean()


@pytest.mark.parametrize("method", METHODS)
def test_flat_mid_grey_mean(method):
    w = np.full((64, 64, 1), 0.5, np.float32)
    out = Dither(method=method)(w, FrameContext(blend_space="display"))
    assert abs(float(out.mean()) - 0.5) < 0.03


@pytest.mark.parametrize("method", ["random", "blue-noise"])
def test_seeded_determinism(method, rng):
    w = smooth(rng)
    f = Dither(method=method, seed=11)
    frames = [3, 8, 3, 0, 8]
    first = {n: f(w, FrameContext(frame=n)) for n in frames[:2]}
    again = {n: f(w, FrameContext(frame=n)) for n in reversed(frames)}
    for n in first:
        np.testing.assert_array_equal(first[n], again[n])
    np.random.seed(123)  # global state must not matter
    np.testing.assert_array_equal(f(w, FrameContext(frame=3)), first[3])
    assert not np.array_equal(first[3], first[8])  # different frames differ
    assert not np.array_equal(first[3], Dither(method=method, seed=12)(w, FrameContext(frame=3)))


@pytest.mark.parametrize("method", ["bayer", "floyd-steinberg", "atkinson"])
def test_static_methods_ignore_frame(method, rng):
    w = smooth(rng)
    f = Dither(method=method)
    np.testing.assert_array_equal(f(w, FrameContext(frame=1)), f(w, FrameContext(frame=2)))


def test_large_dots_are_constant_per_cell(rng):
    w = smooth(rng, h=45, w=62)  # partial cells at the edges
    d = 4
    out = Dither(method="blue-noise", dot_px=d)(w)
    for y in range(0, 45, d):
        for x in range(0, 62, d):
            cell = out[y : y + d, x : x + d]
            assert (cell == cell[:1, :1]).all()


def test_luma_mode_is_grey(rng):
    w = smooth(rng)
    out = Dither(method="floyd-steinberg", mode="luma")(w)
    np.testing.assert_array_equal(out[..., 0], out[..., 1])
    np.testing.assert_array_equal(out[..., 0], out[..., 2])


def test_rgb_mode_blue_noise_is_coloured(rng):
    w = np.full((32, 32, 3), 0.5, np.float32)
    out = Dither(method="blue-noise")(w, FrameContext(blend_space="display"))
    assert (out[..., 0] != out[..., 1]).mean() > 0.2


def _raster_reference(v, levels, kernel):
    v = v.astype(np.float32).copy()
    h, w, _ = v.shape
    out = np.zeros_like(v)
    n = levels - 1
    for y in range(h):
        for x in range(w):
            q = np.clip(np.rint(v[y, x] * n), 0, n) / n
            e = v[y, x] - q
            out[y, x] = q
            for dy, dx, wt in kernel:
                if 0 <= y + dy < h and 0 <= x + dx < w:
                    v[y + dy, x + dx] += e * np.float32(wt)
    return out


@pytest.mark.cpu_levels
@pytest.mark.parametrize("method", list(KERNELS))
@pytest.mark.parametrize("levels", [2, 4])
def test_wavefront_equals_raster_order(method, levels, rng):
    v = rng.random((11, 17, 3), dtype=np.float32)
    got = error_diffuse(v, levels, KERNELS[method])
    ref = _raster_reference(v, levels, KERNELS[method])
    assert (got == ref).mean() > 0.99  # equal but for float summation order at exact ties


def test_bayer_matrix_is_a_permutation():
    m = bayer_matrix(3)
    assert sorted(m.ravel()) == list(range(64))


def test_blue_noise_mask_properties():
    m = blue_noise_mask(64)
    assert m.shape == (64, 64) and not m.flags.writeable
    np.testing.assert_allclose(np.sort(m.ravel()), (np.arange(4096) + 0.5) / 4096, atol=1e-7)
    np.testing.assert_array_equal(m, blue_noise_mask(64))
    f = np.abs(np.fft.fft2(m - m.mean())) ** 2
    r = np.hypot(*np.meshgrid(np.fft.fftfreq(64), np.fft.fftfreq(64)))
    low, high = f[(r > 0) & (r < 0.1)].mean(), f[r > 0.3].mean()
    assert low < 0.05 * high  # blue: little low-frequency energy (white noise: ratio ~1)


@pytest.mark.parametrize("d", [2, 3, 4, 7, 49])
@pytest.mark.parametrize("shape", [(30, 45, 3), (49, 98, 1), (5, 200, 3), (100, 3, 3)])
def test_cell_mean_is_the_box_mean_of_each_cell(d, shape):
    from bary_comp.filters.dither import cell_mean

    v = np.random.default_rng(d).random(shape, dtype=np.float32)
    h, w, c = shape
    got = cell_mean(v, d)
    assert got.shape == (-(-h // d), -(-w // d), c) and got.dtype == np.float32
    for gy in range(got.shape[0]):
        for gx in range(got.shape[1]):
            cell = v[gy * d : (gy + 1) * d, gx * d : (gx + 1) * d].astype(np.float64)
            np.testing.assert_allclose(got[gy, gx], cell.mean(axis=(0, 1)), rtol=0, atol=1e-6)


@pytest.mark.parametrize("d", list(range(1, 65)))
def test_cell_repeat_replicates_each_cell_exactly(d):
    from bary_comp.filters.dither import cell_repeat

    g = np.random.default_rng(d).random((3, 5, 3), dtype=np.float32)
    h, w = 3 * d - (d > 1), 5 * d - (d > 2)  # cropped: partial cells at the edges
    want = np.repeat(np.repeat(g, d, axis=0), d, axis=1)[:h, :w]
    np.testing.assert_array_equal(cell_repeat(g, d, h, w), want)
