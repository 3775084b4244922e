"""Band form of every filter: band by band with the declared halo equals the whole frame.

The reference is the filter itself on the whole frame (today's path); the band form is
filters.run_in_bands. Frames are odd-sized (37 rows x 53 columns), bands of 1, 8 and 16 rows
(halos larger than a band included), with NaN and +/-Inf at band edges and frame edges.
Tolerances are those of docs/filters-in-bands.md: 0 means bit-identical.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

from bary_comp import filters as F
from bary_comp.filters import FrameContext, run_in_bands
from bary_comp.filters.bands import band_context, band_spans
from tests.filters.helpers import EXAMPLES
from tests.imagefiles import write_file

H, W = 37, 53
BANDS = (1, 8, 16)
#: Rows and columns of the special values: frame edges, band edges of 8 and 16 rows, inside.
SPECIAL_AT = ((0, 0), (7, 11), (8, 52), (15, 30), (16, 1), (23, 40), (36, 26), (36, 52))

#: (filter, tolerance on finite frames, tolerance with NaN/Inf). Halo-filters first.
BANDED = [
    (F.Blur(sigma_px=0.7), 0, 1e-6),
    (F.Blur(sigma_px=2.0), 0, 1e-6),
    (F.Blur(sigma_px=5.0), 0, 1e-6),  # halo 20 rows: more than a band
    (F.Blur(sigma_px=10.0), 0, 1e-6),  # the largest truncated Gaussian (halo 40: the frame)
    (F.Blur(sigma_px=2.0, kind="box"), 1e-6, 1e-6),
    (F.Blur(sigma_px=6.0, kind="box"), 1e-6, 1e-6),
    (F.Blur(sigma_px=1.0, kind="median"), 0, 0),
    (F.Blur(sigma_px=2.0, kind="median"), 0, 0),
    (F.Blur(sigma_px=4.0, kind="median"), 0, 0),  # 8-bit path
    (F.Blur(sigma_px=2.0, kind="guided"), 1e-6, 0),
    (F.Blur(sigma_px=5.0, kind="guided", eps=0.01), 1e-6, 0),
    (F.Blur(sigma_px=3.0, kind="guided", guide="t1"), 1e-6, 0),
    (F.DarkenEdges(), 0, 0),
    (F.DarkenEdges(strength=1.0, width_px=6.0), 0, 0),
    (F.Dither(), 0, 0),
    (F.Dither(levels=4, dot_px=3), 0, 0),
    (F.Dither(dot_px=4, mode="luma"), 0, 0),
    (F.Dither(method="blue-noise"), 0, 0),
    (F.Dither(method="blue-noise", dot_px=5, seed=3, motion="boil", boil_frames=2), 0, 0),
    (F.Dither(method="random", seed=7), 0, 0),
    (F.Dither(method="random", dot_px=3, mode="luma"), 0, 0),
    (F.Dither(method="random", dot_px=16, levels=3), 0, 0),  # cells larger than a band
    (F.Halftone(), 0, 0),
    (F.Halftone(shape="square", dots_per_100px=20.0, angles_deg=(45.0,), mode="luma", seed=4), 0, 0),
    (F.Halftone(shape="line", motion="boil"), 0, 0),
    (F.Grain(), 0, 0),
    (F.Grain(strength=0.5, scale_px=4.0, seed=3, motion="fixed"), 0, 0),
    (F.Grain(motion="boil", boil_frames=2), 0, 0),
    (F.Paper(), 0, 0),
    (F.Paper(strength=0.8, scale_px=1.0, fibres=0.0, seed=5, motion="boil"), 0, 0),
    (F.Granulate(), 0, 0),
    (F.Granulate(strength=1.0, scale_px=4.0, seed=2, motion="boil", boil_frames=3), 0, 0),
    (F.Temporal(), 0, 1e-6),
    (F.Temporal(kind="box", radius_frames=1), 0, 1e-6),
    (F.Temporal(kind="median"), 0, 0),
]
POINTWISE = [
    f
    for name in ("hue", "saturation", "levels", "gamma", "contrast", "posterize", "ramp", "invert", "clamp")
    for f in EXAMPLES[name]
]


def pointwise_tolerance(f) -> tuple[float, float]:
    # Every pointwise filter is bit-identical in bands: the kernels that round their SIMD tail
    # otherwise than their vector loop (OkLCh's cv2.transform and cube root, the powers) run
    # row by row at one vector phase (bary_comp.rowwise).
    return (0, 0)


#: Whole-frame settings and a word of the reason each gives.
WHOLE = [
    (F.Blur(sigma_px=12.0), "DCT"),
    (F.Blur(sigma_px=2.0, kind="bilateral"), "bilateral"),
    (F.Dither(method="floyd-steinberg", levels=3), "sequential"),
    (F.Dither(method="atkinson"), "sequential"),
    (F.Dither(method="bayer", motion="flow"), "flow"),
    (F.Halftone(motion="flow", anchor_frames=3), "flow"),
    (F.Grain(motion="flow"), "flow"),
    (F.Paper(motion="flow"), "flow"),
    (F.Granulate(motion="flow"), "flow"),
    (F.Temporal(motion="flow"), "flow"),
    (F.Regions(guide="w", regions=30), "superpixels"),
    (F.Denoise(method="bilateral"), "noise level"),
    (F.Denoise(method="guided", noise_value=0.05), "range"),
    (F.Denoise(method="nlmeans"), "noise level"),
    (F.Denoise(method="tv", strength=2.0), "global"),
    (F.Denoise(method="wavelet", noise_value=0.05), "wavelet"),
    (F.DenoiseTemporal(), "flow"),
    (F.DenoiseTemporal(motion="none", noise_value=0.05), "flow"),
]


def frame(seed: int, c: int = 3, special: bool = False) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.05, 1.05, size=(H, W, c)).astype(np.float32)
    x[10:20, 5:25] = 0.4  # a flat wash with edges, so edge-aware filters have work
    if special:
        for k, (y, xx) in enumerate(SPECIAL_AT):
            x[y, xx, k % c] = (np.nan, np.inf, -np.inf)[k % 3]
    return x


def context(blend_space: str, c: int, frame_no: int = 5) -> FrameContext:
    rng = np.random.default_rng(frame_no)
    near = {
        o: np.clip(frame(100 + o, c) + rng.normal(0, 0.02, (H, W, c)).astype(np.float32), 0, 1) for o in (-2, -1, 1)
    }  # offset +2 missing: the end of the sequence
    return FrameContext(frame=frame_no, blend_space=blend_space, guides={"t1": frame(7, 3)}, neighbours=near)


def assert_same(got: np.ndarray, want: np.ndarray, tol: float) -> None:
    assert got.dtype == np.float32 and got.shape == want.shape
    if tol == 0:
        np.testing.assert_array_equal(got, want)
        return
    np.testing.assert_array_equal(np.isfinite(got), np.isfinite(want))
    bad = ~np.isfinite(want)
    np.testing.assert_array_equal(got[bad], want[bad])
    np.testing.assert_allclose(got[~bad], want[~bad], rtol=0, atol=tol)


def forced_bands(chain, w: np.ndarray, ctx: FrameContext, band_rows: int, halo_rows: int) -> np.ndarray:
    """The band form with a halo of our choosing (to show a declared halo is needed)."""
    out = np.empty(w.shape, np.float32)
    for y0, y1, a, b in band_spans(w.shape[0], band_rows, halo_rows):
        out[y0:y1] = F.Chain(chain)(w[a:b], band_context(ctx, a, b, w.shape[0]))[y0 - a : y1 - a]
    return out


@pytest.mark.cpu_levels
@pytest.mark.parametrize(
    "f,tol,tol_special",
    [pytest.param(*case, id=str(case[0])) for case in BANDED]
    + [pytest.param(f, *pointwise_tolerance(f), id=str(f)) for f in POINTWISE],
)
@pytest.mark.parametrize("special", [False, True], ids=["finite", "nan-inf"])
@pytest.mark.parametrize("blend_space,c", [("linear", 3), ("display", 1)])
def test_bands_equal_the_whole_frame(f, tol, tol_special, special, blend_space, c):
    assert not f.footprint(H, W).whole_frame
    w = frame(1, c, special)
    ctx = context(blend_space, c)
    want = f(w, ctx)
    for band_rows in BANDS:
        assert_same(run_in_bands(f, w, ctx, band_rows=band_rows), want, tol_special if special else tol)


@pytest.mark.parametrize("f,word", [pytest.param(*case, id=str(case[0])) for case in WHOLE])
def test_whole_frame_filters_say_why_and_are_run_whole(f, word):
    fp = f.footprint(H, W)
    assert fp.whole_frame and fp.by == f.name and word in fp.reason
    w = frame(2, 3)
    ctx = context("linear", 3)
    np.testing.assert_array_equal(run_in_bands(f, w, ctx, band_rows=8), f(w, ctx))


@pytest.mark.parametrize(
    "f",
    [
        F.Blur(sigma_px=12.0),
        F.Blur(sigma_px=2.0, kind="bilateral"),
        F.Dither(method="floyd-steinberg"),
        F.Regions(guide="w", regions=30),
        F.Denoise(method="tv", strength=2.0),
        F.Denoise(method="nlmeans"),
    ],
    ids=str,
)
def test_whole_frame_filters_do_need_the_whole_frame(f):
    # Cut into bands with a generous halo, they still differ: the declaration is not caution.
    w = frame(3, 3)
    ctx = context("display", 3)
    assert not np.array_equal(forced_bands(f, w, ctx, 8, 12), f(w, ctx))


@pytest.mark.parametrize(
    "f",
    [
        F.Blur(sigma_px=2.0),
        F.Blur(sigma_px=2.0, kind="median"),
        F.Blur(sigma_px=2.0, kind="guided"),
        F.Dither(dot_px=4),
        F.DarkenEdges(),
    ],
    ids=str,
)
def test_the_declared_halo_is_needed(f):
    w = frame(4, 3)
    ctx = context("display", 3)
    rows = f.footprint(H, W).rows
    want = f(w, ctx)
    # Bands of 7 rows: not a multiple of the dither cell, whose edges would otherwise match.
    np.testing.assert_array_equal(forced_bands(f, w, ctx, 7, rows), want)
    assert not np.array_equal(forced_bands(f, w, ctx, 7, rows - 1), want)


@pytest.mark.cpu_levels
@pytest.mark.parametrize("f", [F.Dither(method="random"), F.Halftone(), F.Grain(), F.Paper()], ids=str)
def test_positional_patterns_follow_the_frame_row(f):
    # Without the band's row offset, a band would get the pattern of the frame's top rows.
    w = frame(5, 3)
    ctx = context("display", 3)
    want = f(w, ctx)[16:32]
    assert not np.array_equal(f(w[16:32], ctx), want)
    np.testing.assert_array_equal(f(w[16:32], band_context(ctx, 16, 32, H)), want)


@pytest.mark.cpu_levels
@pytest.mark.parametrize("sigma_px", [10.5, 12.0, 30.0])
@pytest.mark.parametrize("special", [False, True], ids=["finite", "nan-inf"])
def test_large_gaussian_bands_equal_the_dct_path(sigma_px, special):
    # Above 10 px the whole frame goes through the DCT and a band through the kernel truncated
    # at 6 sigma: equal within float32 rounding, also where the frame is smaller than the
    # kernel (repeated reflections) and where a band is a single row.
    f = F.Blur(sigma_px=sigma_px)
    halo = math.ceil(6 * sigma_px)
    ctx = FrameContext(blend_space="linear")
    tall = np.concatenate([frame(11, 3, special)] * 9)[:301, :41]
    for w, bands in ((tall, (1, 16, 64)), (frame(12, 3, special), (1, 8, 16))):
        fp = f.footprint(*w.shape[:2])
        assert fp.whole_frame == (4 * halo > w.shape[0])
        assert fp.whole_frame or fp.rows == halo
        want = f(w, ctx)
        for band_rows in bands:
            assert_same(forced_bands(f, w, ctx, band_rows, halo), want, 3e-6)
            if not fp.whole_frame:
                assert_same(run_in_bands(f, w, ctx, band_rows=band_rows), want, 3e-6)


@pytest.mark.cpu_levels
@pytest.mark.parametrize("blend_space", ["linear", "display"])
@pytest.mark.parametrize("special", [False, True], ids=["finite", "nan-inf"])
def test_large_gaussian_band_form_in_strips_and_blocks(monkeypatch, special, blend_space):
    # The band form blurs in strips of columns (each read with the halo's columns either
    # side) and blocks of rows; small strips and blocks put their edges all over a small frame.
    # Only the rows a band keeps are blurred and encoded (display blend space).
    blur = importlib.import_module("bary_comp.filters.blur")
    monkeypatch.setattr(blur, "_BAND_STRIP_COLS", 16)
    monkeypatch.setattr(blur, "_BAND_BLOCK", 5)
    f = F.Blur(sigma_px=10.5)
    ctx = FrameContext(blend_space=blend_space)
    w = np.concatenate([np.concatenate([frame(14, 3, special)] * 9)[:301]] * 2, axis=1)[:, :90]
    want = f(w, ctx)
    for band_rows in (1, 16, 64):
        assert_same(run_in_bands(f, w, ctx, band_rows=band_rows), want, 3e-6)


def test_only_the_large_gaussian_alone_reads_its_halo_without_filtering_it():
    # Short bands cost the band form of the large Gaussian nothing more per row: it filters
    # only the rows its halo makes exact. Any other filter, or a chain, works on the halo.
    assert F.Blur(sigma_px=12.0).footprint(1080, 1920).halo_read_only
    assert not F.Blur(sigma_px=10.0).footprint(1080, 1920).halo_read_only
    assert not F.parse("blur=sigma_px=12,levels=gamma=2").footprint(1080, 1920).halo_read_only
    assert not F.parse("blur=sigma_px=12,blur=sigma_px=11").footprint(1080, 1920).halo_read_only


@pytest.mark.cpu_levels
def test_scanned_paper_in_bands(tmp_path):
    codes = np.random.default_rng(8).integers(0, 256, size=(20, 24, 3)).astype(np.uint8)
    path = tmp_path / "scan.png"
    write_file(path, codes)
    w = frame(6, 3)
    ctx = FrameContext(frame=3, blend_space="display")
    for f in (F.Paper(texture=str(path)), F.Paper(texture=str(path), motion="boil", seed=2)):
        assert f.footprint(H, W).pointwise
        want = f(w, ctx)
        for band_rows in BANDS:
            np.testing.assert_array_equal(run_in_bands(f, w, ctx, band_rows=band_rows), want)


def test_a_chain_adds_halos_and_names_the_filter_that_needs_the_whole_frame():
    chain = F.parse("blur=sigma_px=2,dither=dot_px=3,blur=sigma_px=1:kind=median,hue=shift_deg=30")
    fp = chain.footprint(H, W)
    assert (fp.rows, fp.whole_frame, fp.finite_only) == (8 + 2 + 1, False, True)
    assert F.parse("hue=shift_deg=30,levels=gamma=2").footprint(H, W).pointwise
    whole = (chain + F.parse("regions=guide=w,dither=method=atkinson")).footprint(H, W)
    assert whole.whole_frame and whole.by == "regions" and "superpixels" in whole.reason
    assert F.Chain().footprint(H, W).pointwise


@pytest.mark.cpu_levels
@pytest.mark.parametrize("special", [False, True], ids=["finite", "nan-inf"])
def test_a_chain_in_bands_equals_the_whole_frame(special):
    chain = F.parse(
        "blur=sigma_px=3,darken_edges,dither=method=random:dot_px=3,grain,"
        "blur=sigma_px=1:kind=median,temporal=radius_frames=1"
    )
    w = frame(9, 3, special)
    ctx = context("linear", 3)
    want = chain(w, ctx)
    for band_rows in BANDS:
        np.testing.assert_array_equal(run_in_bands(chain, w, ctx, band_rows=band_rows), want)


def test_every_library_filter_declares_its_footprint():
    for name, items in EXAMPLES.items():
        for f in items:
            assert f.footprint(H, W).reason != "no band form declared", name


def test_band_context_and_run_in_bands_reject_what_does_not_fit():
    w = frame(10, 1)
    with pytest.raises(F.FilterError, match="does not fit"):
        F.Grain()(w, FrameContext(row0=10, frame_height=H))
    with pytest.raises(F.FilterError, match="band_rows"):
        run_in_bands(F.Grain(), w, band_rows=0)
    with pytest.raises(F.FilterError, match="whole frame"):
        run_in_bands(F.Grain(), w, FrameContext(frame_height=100))


@pytest.mark.cpu_levels
@pytest.mark.parametrize("f", [F.DarkenEdges(), F.Blur(sigma_px=2.0, kind="guided")], ids=str)
def test_finite_only_filters_need_the_whole_frame_with_nan(f):
    # The fill value of a non-finite pixel is the frame's finite mean: a band's would differ,
    # so run_in_bands runs such a frame whole.
    assert f.footprint(H, W).finite_only
    w = frame(13, 3, special=True)
    ctx = context("display", 3)
    assert not np.array_equal(forced_bands(f, w, ctx, 8, f.footprint(H, W).rows), f(w, ctx), equal_nan=True)
    np.testing.assert_array_equal(run_in_bands(f, w, ctx, band_rows=8), f(w, ctx))
