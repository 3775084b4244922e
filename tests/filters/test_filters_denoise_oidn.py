"""denoise=method=oidn: Open Image Denoise called here, directly through pyoidn, is the reference
(W in linear light, hdr, inputScale 1); the filter's own parts are checked against it: the
blend space, the strength, grey W, non-finite pixels, the albedo and normal passes read from
renderers' files, the band form, and the errors."""

from __future__ import annotations

import cv2
import numpy as np
import pyoidn
import pytest

from bary_comp import filters as F
from bary_comp.errors import BaryCompError
from bary_comp.filters import FilterError, FrameContext, run_in_bands
from bary_comp.filters import denoise_oidn as oidn
from bary_comp.filters.bands import band_context, band_spans
from tests.filters import references as ref
from tests.filters.helpers import smooth
from tests.imagefiles import write_file

H, W = 48, 64


def direct(colour, albedo=None, normal=None, quality=6):
    """OIDN's RT filter on float32 linear images, as its documentation sets it up."""
    colour = np.ascontiguousarray(colour, np.float32)
    out = np.empty_like(colour)
    device = pyoidn.Device()
    device.commit()
    flt = pyoidn.Filter(device, "RT")
    for name, image in (("color", colour), ("albedo", albedo), ("normal", normal)):
        if image is not None:
            flt.set_image(name, np.ascontiguousarray(image, np.float32), pyoidn.OIDN_FORMAT_FLOAT3)
    flt.set_image("output", out, pyoidn.OIDN_FORMAT_FLOAT3)
    flt.set_bool("hdr", True)
    flt.set_float("inputScale", 1.0)
    flt.set_int("quality", quality)
    flt.commit()
    flt.execute()
    assert device.get_error() is None
    flt.release()
    device.release()
    return out


def lit_scene(rng, h=H, w=W, spp=8):
    """A smooth lit W with an HDR highlight, and a path-tracer-like noisy copy: the mean of
    ``spp`` exponential samples per pixel (heavy-tailed, mean preserved)."""
    clean = (0.15 + 0.7 * smooth(rng, h, w, 3, sigma=6.0)).astype(np.float32)
    clean[h // 4 : h // 4 + 6, w // 2 : w // 2 + 6] = 3.0
    noisy = (clean * rng.exponential(1.0, (spp, h, w, 3)).mean(axis=0)).astype(np.float32)
    return clean, noisy


def rms(a, b):
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - b) ** 2)))


def test_the_library_constants_are_the_libraries():
    """The band form's halo rests on OIDN's tile overlap and alignment: read them back."""
    x = np.zeros((64, 64, 3), np.float32)
    device = pyoidn.Device()
    device.commit()
    for quality in oidn.QUALITIES.values():
        for passes in ((), ("albedo",), ("albedo", "normal")):
            flt = pyoidn.Filter(device, "RT")
            for name in ("color", "output", *passes):
                flt.set_image(name, x, pyoidn.OIDN_FORMAT_FLOAT3)
            flt.set_bool("hdr", True)
            flt.set_int("quality", quality)
            flt.commit()
            assert (flt.get_int("tileOverlap"), flt.get_int("tileAlignment")) == (oidn.CONTEXT_ROWS, oidn.ALIGN_ROWS)
            flt.release()
    device.release()


@pytest.mark.parametrize("quality", ["high", "balanced", "fast"])
def test_linear_w_is_oidn_on_it(quality, rng):
    clean, noisy = lit_scene(rng)
    got = F.Denoise(quality=quality)(noisy)
    np.testing.assert_array_equal(got, direct(noisy, quality=oidn.QUALITIES[quality]))
    # It removes most of the noise, and the highlight keeps its HDR value (no clip at 1).
    assert rms(got, clean) < 0.5 * rms(noisy, clean)
    spot = got[H // 4 + 1 : H // 4 + 5, W // 2 + 1 : W // 2 + 5]
    assert abs(float(spot.mean()) - 3.0) < 0.3


def test_display_w_is_denoised_in_linear_light(rng):
    _, noisy = lit_scene(rng)
    display = ref.srgb_encode(np.clip(noisy, 0, None)).astype(np.float32)
    got = F.Denoise()(display, FrameContext(blend_space="display"))
    want = ref.srgb_encode(direct(ref.srgb_decode(display).astype(np.float32)))
    np.testing.assert_allclose(got, want, rtol=2e-6, atol=2e-6)  # float32 sRGB either way


@pytest.mark.parametrize("strength", [0.0, 0.25, 0.5, 1.0])
def test_strength_is_the_share_of_oidns_result(strength, rng):
    _, noisy = lit_scene(rng)
    got = F.Denoise(strength=strength)(noisy)
    want = noisy + strength * (direct(noisy).astype(np.float64) - noisy)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
    if strength == 0.0:
        np.testing.assert_array_equal(got, noisy)


def test_grey_w_is_the_mean_of_its_grey_denoised(rng):
    _, noisy = lit_scene(rng)
    grey = noisy[:, :, :1].copy()
    got = F.Denoise()(grey)
    want = direct(np.repeat(grey, 3, axis=2)).mean(axis=2, keepdims=True)
    assert got.shape == grey.shape
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)


def test_negative_values_enter_as_zero_and_non_finite_pixels_stay(rng):
    _, noisy = lit_scene(rng)
    w = noisy.copy()
    w[3, 4] = (np.nan, np.inf, -np.inf)
    w[10, 10] = -0.5
    got = F.Denoise()(w)
    clean_in = np.nan_to_num(w, nan=0.0, posinf=0.0, neginf=0.0).clip(0, None)
    want = direct(clean_in)
    want[3, 4] = w[3, 4]
    np.testing.assert_array_equal(got, want)


def test_the_recorded_filtergraph_names_the_method():
    # A recipe records str(chain): with the method written, a change of default cannot
    # change what a recorded recipe renders.
    assert str(F.parse("denoise")) == "denoise=method=oidn"
    assert str(F.parse("denoise=strength=0.5")) == "denoise=strength=0.5:method=oidn"
    assert str(F.parse("denoise=method=bilateral:strength=2")) == "denoise=strength=2.0:method=bilateral"
    for text in ("denoise", "denoise=quality=fast:albedo=a.exr", "denoise=method=tv"):
        assert F.parse(str(F.parse(text))) == F.parse(text)


@pytest.mark.parametrize(
    "text, word",
    [
        ("denoise=strength=1.5", "strength is in [0, 1]"),
        ("denoise=normal=n.exr", "only with an albedo pass"),
        ("denoise=method=tv:quality=fast", "option of method=oidn"),
        ("denoise=method=bilateral:albedo=a.exr", "option of method=oidn"),
    ],
)
def test_options_that_do_not_go_together(text, word):
    with pytest.raises(FilterError, match=word.replace("[", r"\[").replace("]", r"\]")):
        F.parse(text)


# --- bands -------------------------------------------------------------------------------


def tall(rng, h=300, w=24):
    return lit_scene(rng, h, w)[1]


def in_bands(f, w, band_rows, halo, ctx=None):
    """``f`` band by band with ``halo`` rows (filters.bands' cutting), whatever its footprint."""
    ctx = FrameContext() if ctx is None else ctx
    out = np.empty_like(w)
    for y0, y1, a, b in band_spans(w.shape[0], band_rows, halo):
        out[y0:y1] = f(w[a:b], band_context(ctx, a, b, w.shape[0]))[y0 - a : y1 - a]
    return out


def test_whole_frames_up_to_4k_bands_above():
    f = F.Denoise()
    assert f.footprint(2304, 4096).whole_frame and "1.4 times" in f.footprint(2160, 3840).reason
    assert f.footprint(4320, 7680).rows == oidn.CONTEXT_ROWS + oidn.ALIGN_ROWS - 1 == 111
    assert F.Denoise(strength=0.0).footprint(2160, 3840).pointwise


@pytest.mark.parametrize("band_rows", [7, 16, 45])
def test_bands_with_the_declared_halo_are_the_whole_frame_bit_for_bit(band_rows, rng):
    w = tall(rng)
    f = F.Denoise(quality="fast")
    np.testing.assert_array_equal(in_bands(f, w, band_rows, oidn.band_rows_needed()), f(w))


def test_the_halo_and_the_grid_are_both_needed(rng):
    w = tall(rng)
    f = F.Denoise(quality="fast")
    whole = f(w)

    assert not np.array_equal(in_bands(f, w, 40, 48), whole)  # half the context
    # Without the cut to the grid of 16 rows: bands starting off the grid differ.
    np.testing.assert_array_equal(in_bands(f, w, 40, 111), whole)
    unaligned = np.empty_like(w)
    for y0, y1, a, b in band_spans(w.shape[0], 40, 111):
        a2 = a - a % 8 if a % 16 else a  # a start on the grid of 8, off the grid of 16
        got = oidn.oidn_rgb(np.ascontiguousarray(w[a2:b]), quality="fast")
        unaligned[y0:y1] = got[y0 - a2 : y1 - a2]
    assert not np.array_equal(unaligned, whole)


# --- albedo and normal passes ---------------------------------------------------------------


def passes_scene(rng, h=H, w=W):
    """Clean passes (albedo: a fine checker of two materials; normal: a fold), a noisy W lit by them."""
    checker = (np.arange(h)[:, None] // 3 + np.arange(w)[None, :] // 3) % 2
    albedo = np.where(checker[:, :, None] == 0, 0.8, 0.3) * np.ones((h, w, 3))
    nx = np.where(np.arange(h)[:, None] < h // 2, 0.6, -0.6) * np.ones((h, w))
    normal = np.stack([nx, np.zeros_like(nx), np.sqrt(1 - nx**2)], axis=2)
    light = 0.4 + 0.5 * (normal[:, :, :1] > 0)
    clean = (albedo * light).astype(np.float32)
    noisy = (clean * rng.exponential(1.0, (2, h, w, 3)).mean(axis=0)).astype(np.float32)
    return clean, noisy, albedo.astype(np.float32), normal.astype(np.float32)


LAYOUTS = {
    # renderer: channel names of W's multilayer file (colour, albedo, normal)
    "blender": (
        [f"ViewLayer.Combined.{c}" for c in "RGB"]
        + [f"ViewLayer.Denoising Albedo.{c}" for c in "RGB"]
        + [f"ViewLayer.Denoising Normal.{c}" for c in "XYZ"]
    ),
    "arnold": list("RGB") + [f"denoise_albedo.{c}" for c in "RGB"] + [f"N.{c}" for c in "XYZ"],
    "renderman": list("RGB") + [f"albedo.{c}" for c in "rgb"] + [f"normal.{c}" for c in "rgb"],
}


@pytest.mark.parametrize("renderer", LAYOUTS)
def test_passes_are_read_from_the_layers_of_ws_own_file(renderer, tmp_path, rng):
    clean, noisy, albedo, normal = passes_scene(rng)
    for frame in (1, 2):
        pixels = np.concatenate([noisy * frame, albedo, normal], axis=2)
        write_file(tmp_path / f"w.{frame:04d}.exr", pixels, pixel_type="half", channels=LAYOUTS[renderer])
    spec = str(tmp_path / "w.####.exr")
    f = F.Denoise(albedo=spec, normal=spec)
    f.preflight(W, H)
    half = lambda x: x.astype(np.float16).astype(np.float32)  # noqa: E731 - stored as half
    for frame in (1, 2):
        got = f(half(noisy * frame), FrameContext(frame=frame))
        want = direct(half(noisy * frame), half(albedo), half(normal))
        np.testing.assert_array_equal(got, want)
    # The passes keep the texture that the colour alone loses in the noise.
    got = f(half(noisy), FrameContext(frame=1))
    assert rms(got, clean) < 0.6 * rms(F.Denoise()(half(noisy)), clean)


def test_a_pass_of_its_own_file_and_a_still(tmp_path, rng):
    _, noisy, albedo, normal = passes_scene(rng)
    write_file(tmp_path / "albedo.exr", albedo, pixel_type="float")
    write_file(tmp_path / "normal.exr", normal, pixel_type="float", channels=("X", "Y", "Z"))
    f = F.Denoise(albedo=str(tmp_path / "albedo.exr"), normal=str(tmp_path / "normal.exr"))
    np.testing.assert_array_equal(f(noisy, FrameContext(frame=7)), direct(noisy, albedo, normal))
    g = F.Denoise(albedo=str(tmp_path / "albedo.exr"))
    np.testing.assert_array_equal(g(noisy), direct(noisy, albedo))


def test_passes_in_bands(tmp_path, rng):
    h = 300
    clean, noisy, albedo, normal = passes_scene(rng, h=h, w=24)
    write_file(tmp_path / "a.0003.exr", albedo, pixel_type="float")
    f = F.Denoise(albedo=str(tmp_path / "a.####.exr"), quality="fast")
    ctx = FrameContext(frame=3)
    np.testing.assert_array_equal(in_bands(f, noisy, 50, oidn.band_rows_needed(), ctx), f(noisy, ctx))
    np.testing.assert_array_equal(run_in_bands(f, noisy, ctx, band_rows=50), f(noisy, ctx))  # whole here


def test_pass_errors_name_the_file_and_the_frame(tmp_path, rng):
    _, noisy, albedo, _ = passes_scene(rng)
    write_file(tmp_path / "a.0001.exr", albedo, pixel_type="float")
    f = F.Denoise(albedo=str(tmp_path / "a.####.exr"))
    with pytest.raises(BaryCompError) as err:
        f(noisy, FrameContext(frame=2))
    assert err.value.frame == 2 and "a.0002.exr" in str(err.value)
    with pytest.raises(FilterError, match=r"is 64 x 48 px, W is 32 x 48 px"):
        f.preflight(32, 48)
    with pytest.raises(FilterError, match="no such file"):
        F.Denoise(albedo=str(tmp_path / "missing.exr")).preflight(W, H)
    write_file(tmp_path / "codes.png", (albedo * 255).astype(np.uint8))
    with pytest.raises(FilterError, match="must be float data"):
        F.Denoise(albedo=str(tmp_path / "codes.png")).preflight(W, H)
    layers = [f"ViewLayer.Combined.{c}" for c in "RGB"] + [f"ViewLayer.Diffuse.{c}" for c in "RGB"]
    write_file(tmp_path / "w.exr", np.concatenate([noisy, noisy], axis=2), channels=layers)
    with pytest.raises(FilterError, match=r"no normal pass among the layers ViewLayer.Combined, ViewLayer.Diffuse"):
        F.Denoise(albedo=str(tmp_path / "a.####.exr"), normal=str(tmp_path / "w.exr")).preflight(W, H)


def test_without_oidn_the_preflight_says_so(monkeypatch):
    import importlib

    monkeypatch.setattr(importlib.import_module("bary_comp.filters.denoise"), "available", lambda: False)
    with pytest.raises(FilterError, match="needs Open Image Denoise"):
        F.Denoise().preflight(W, H)
    F.Denoise(method="bilateral").preflight(W, H)  # the classical methods do not need it


def test_the_renderer_in_bands_gives_the_whole_frames_bytes(tmp_path, monkeypatch, rng):
    """Through the renderer, OIDN with passes from W's own multilayer files, in bands (as for a
    frame above 4096 x 2304) and whole: the same float EXR bytes."""
    import importlib

    from bary_comp import render
    from bary_comp.pipeline import banded
    from tests.imagefiles import read_file

    h, w = 300, 24
    layers = LAYOUTS["blender"]
    for f in (1, 2):
        _, noisy, albedo, normal = passes_scene(rng, h=h, w=w)
        write_file(tmp_path / "W" / f"w.{f:04d}.exr", np.concatenate([noisy, albedo, normal], axis=2), channels=layers)
        for name in ("t0", "t1"):
            write_file(tmp_path / name.upper() / f"{name}.{f:04d}.exr", rng.random((h, w, 3)).astype(np.float32))
    module = importlib.import_module("bary_comp.filters.denoise")
    monkeypatch.setattr(module, "OIDN_WHOLE_PIXELS", 0)
    monkeypatch.setattr(banded, "BAND_ROWS", 40)
    monkeypatch.setattr(banded, "HALO_FACTOR", 1)
    heights: list[int] = []
    real = module.oidn_rgb
    monkeypatch.setattr(module, "oidn_rgb", lambda x, *a, **k: heights.append(x.shape[0]) or real(x, *a, **k))
    chain = f"denoise=quality=fast:albedo={tmp_path / 'W'}:normal={tmp_path / 'W'}"
    for whole in (False, True):
        if whole:
            monkeypatch.setenv(banded.WHOLE_FRAMES_ENV, "1")
        out = tmp_path / ("whole" if whole else "bands") / "c.####.exr"
        heights.clear()
        render(str(tmp_path / "T0"), str(tmp_path / "T1"), str(tmp_path / "W"), str(out), chain=chain, exr_type="float")
        assert (max(heights) == h) if whole else (max(heights) < h), heights
    for f in (1, 2):
        got, want = (read_file(tmp_path / d / f"c.{f:04d}.exr") for d in ("bands", "whole"))
        np.testing.assert_array_equal(got, want)


def test_a_pass_larger_than_ws_proxy_is_resized_to_it(tmp_path, rng):
    # The tuner denoises downscaled proxies of W; the passes on disk are at W's full size.
    _, noisy, albedo, _ = passes_scene(rng, h=2 * H, w=2 * W)
    write_file(tmp_path / "a.exr", albedo, pixel_type="float")
    small = cv2.resize(noisy, (W, H), interpolation=cv2.INTER_AREA)
    want = direct(small, cv2.resize(albedo, (W, H), interpolation=cv2.INTER_AREA))
    np.testing.assert_array_equal(F.Denoise(albedo=str(tmp_path / "a.exr"))(small), want)
