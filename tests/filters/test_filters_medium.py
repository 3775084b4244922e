"""The medium: paper texture, pigment granulation, darkened wash edges, region abstraction."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp import filters as F
from bary_comp.filters import FilterError, FrameContext
from tests.imagefiles import write_file

DISPLAY = FrameContext(frame=0, blend_space="display")


def steps(h=64, w=80):
    """Piecewise-flat W: four washes meeting at straight edges."""
    x = np.zeros((h, w, 3), np.float32)
    x[:, :] = (0.2, 0.3, 0.25)
    x[:, 40:] = (0.8, 0.7, 0.9)
    x[32:, :20] = (0.5, 0.5, 0.5)
    return x


# ---- paper -----------------------------------------------------------------------------------


def test_paper_modulates_by_a_normalised_texture(rng):
    w = np.full((96, 96, 1), 0.5, np.float32)
    out = F.paper(w, strength=0.2, ctx=DISPLAY)
    p = (out[:, :, 0] / 0.5 - 1) / 0.2
    assert abs(p.mean()) < 1e-4 and abs(p.std() - 1) < 1e-3
    assert (F.paper(np.zeros_like(w), strength=0.9, ctx=DISPLAY) == 0).all()


def test_paper_procedural_fixed_is_the_same_on_every_frame_and_boil_is_not():
    w = np.full((40, 40, 1), 0.5, np.float32)
    a, b = (F.paper(w, ctx=FrameContext(frame=f)) for f in (3, 4))
    np.testing.assert_array_equal(a, b)
    a, b = (F.paper(w, motion="boil", ctx=FrameContext(frame=f)) for f in (3, 4))
    assert not np.array_equal(a, b)


def test_paper_texture_tiled_equals_numpy(tmp_path, rng):
    codes = rng.integers(0, 256, size=(20, 24, 3)).astype(np.uint8)
    path = tmp_path / "paper.png"
    write_file(path, codes)
    w = np.full((50, 60, 1), 0.5, np.float32)
    out = F.paper(w, strength=0.3, texture=str(path), ctx=DISPLAY)
    stored = codes.astype(np.float64) / 255.0
    y = stored @ np.array([0.2126, 0.7152, 0.0722])
    tiled = np.tile(y, (3, 3))[:50, :60]
    p = (tiled - tiled.mean()) / tiled.std()
    np.testing.assert_allclose(out[:, :, 0], 0.5 * (1 + 0.3 * p), atol=2e-5)


def test_paper_texture_scaled_to_the_frame(tmp_path):
    ramp = np.tile(np.linspace(0, 255, 40).astype(np.uint8)[None, :, None], (20, 1, 3))
    path = tmp_path / "ramp.png"
    write_file(path, ramp)
    w = np.full((40, 80, 1), 0.5, np.float32)
    out = F.paper(w, strength=0.2, texture=str(path), fit="scale", ctx=DISPLAY)[:, :, 0]
    assert (np.diff(out[5]) >= -1e-6).all() and out[5, -1] > out[5, 0]  # one ramp across the frame


@pytest.mark.parametrize(
    "fit, size, needs",
    [("tile", (100, 30), "up to the frame"), ("tile", (8, 8), "16 x 16"), ("scale", (30, 30), "aspect ratio")],
)
def test_paper_texture_that_does_not_fit_names_the_file(tmp_path, fit, size, needs):
    path = tmp_path / "scan.png"
    write_file(path, np.zeros((size[1], size[0], 3), np.uint8))
    f = F.Paper(texture=str(path), fit=fit)
    with pytest.raises(FilterError, match="scan.png") as exc:
        f.preflight(60, 40)
    assert needs in str(exc.value)


def test_paper_texture_unreadable_names_the_file(tmp_path):
    path = tmp_path / "broken.png"
    path.write_bytes(b"not an image")
    with pytest.raises(FilterError, match="broken.png.*cannot be read"):
        F.Paper(texture=str(path)).preflight(60, 40)
    with pytest.raises(FilterError, match="missing.png"):
        F.Paper(texture=str(tmp_path / "missing.png")).preflight(60, 40)


def test_paper_path_round_trips_and_rejects_separators(tmp_path):
    f = F.Paper(texture="scans/rice.png", fit="scale")
    assert F.parse(str(f)) == F.Chain([f])
    assert F.loads_chain(F.dumps_chain(F.Chain([f]))) == F.Chain([f])
    with pytest.raises(FilterError, match="texture"):
        F.Paper(texture="a,b.png")


# ---- granulate -------------------------------------------------------------------------------


def test_granulation_is_the_grain_texture_scaled_by_coverage():
    from tests.filters.references import grain_texture

    w = np.repeat(np.linspace(0, 1, 11, dtype=np.float32), 8)[None, :, None].repeat(64, axis=0)
    out = F.granulate(w, strength=0.4, scale_px=2.0, seed=6, ctx=FrameContext(frame=9, blend_space="display"))
    g = grain_texture(64, 88, 2.0, 6, 0)[:, :, 0]  # motion=fixed: the texture of frame 0
    want = w[:, :, 0] + 0.4 * 4 * w[:, :, 0] * (1 - w[:, :, 0]) * g
    np.testing.assert_allclose(out[:, :, 0], want, atol=1e-5)
    np.testing.assert_array_equal(out[:, :8], w[:, :8])  # empty wash
    np.testing.assert_array_equal(out[:, -8:], w[:, -8:])  # full wash


# ---- darken_edges ----------------------------------------------------------------------------


@pytest.mark.parametrize("width_px", [1.0, 2.5])
def test_edge_darkening_changes_w_only_near_edges(width_px):
    from bary_comp.filters.edges import edge_radius_px

    w = steps()
    out = F.darken_edges(w, strength=0.6, width_px=width_px, ctx=DISPLAY)
    # Distance of each pixel to the nearest change of W (numpy, over a square neighbourhood).
    r = edge_radius_px(width_px)
    changed = np.abs(out - w).max(axis=2) > 1e-6
    h, wd = w.shape[:2]
    near = np.zeros((h, wd), bool)
    for y in range(h):
        for x in range(wd):
            win = w[max(0, y - r) : y + r + 1, max(0, x - r) : x + r + 1]
            near[y, x] = np.ptp(win.reshape(-1, 3), axis=0).max() > 0
    assert not (changed & ~near).any()
    assert changed[:, 39].all() and changed[:, 40].all()  # both sides of the vertical edge
    assert (out <= w + 1e-6).all()  # darker, never lighter


def test_edge_darkening_leaves_ramps_alone():
    ramp = np.linspace(0.1, 0.9, 64, dtype=np.float32)[None, :, None].repeat(32, axis=0)
    out = F.darken_edges(ramp, strength=1.0, width_px=2.0, ctx=DISPLAY)
    np.testing.assert_allclose(out[:, 9:-9], ramp[:, 9:-9], atol=1e-5)


# ---- regions ---------------------------------------------------------------------------------


def test_regions_make_w_constant_in_each_region(rng):
    from bary_comp.filters.regions import region_labels

    t1 = np.clip(steps() + rng.normal(0, 0.02, steps().shape), 0, 1).astype(np.float32)
    w = rng.random((64, 80, 3)).astype(np.float32)
    ctx = FrameContext(blend_space="display", guides={"t1": t1})
    out = F.regions(w, regions=12, ctx=ctx)
    labels = region_labels(t1, "slic", 12, 10.0)
    for lab in np.unique(labels):
        inside = out[labels == lab]
        assert (inside == inside[0]).all()
        np.testing.assert_allclose(inside[0], w[labels == lab].mean(axis=0), rtol=1e-5)
    assert len(np.unique(labels)) >= 4


def test_region_labels_are_scikit_image_slic_on_a_small_guide(rng):
    from skimage.segmentation import slic

    from bary_comp.filters.regions import region_labels

    g = rng.random((40, 50, 3))
    want = slic(g, n_segments=20, compactness=10.0, start_label=0, channel_axis=-1)
    np.testing.assert_array_equal(region_labels(g.astype(np.float32), "slic", 20, 10.0), want)


def test_regions_need_their_guide():
    with pytest.raises(FilterError, match="guide=t1 needs"):
        F.regions(np.zeros((8, 8, 1), np.float32))


def test_regions_follow_t1_not_w(rng):
    t1 = steps()
    w = rng.random((64, 80, 1)).astype(np.float32)
    out = F.regions(w, regions=8, compactness=20.0, ctx=FrameContext(guides={"t1": t1}))
    # Each wash of T1 is flat in the result, apart from the few superpixels straddling an edge.
    assert np.mean(np.abs(np.diff(out[2:30, 2:36], axis=1)) > 0) < 0.1


@pytest.mark.parametrize("blend_space", ["linear", "display"])
def test_edge_darkening_equals_numpy(rng, blend_space):
    from tests.filters import references as ref

    w = np.clip(steps() + rng.normal(0, 0.05, steps().shape), 0, 1).astype(np.float32)
    out = F.darken_edges(w, strength=0.7, width_px=1.5, ctx=FrameContext(blend_space=blend_space))
    d = ref.srgb_encode(w.astype(np.float64)) if blend_space == "linear" else w.astype(np.float64)
    g = ref.gaussian_blur(d, 1.5, 6)  # radius ceil(4 sigma)
    want = d * (1 - 0.7 * np.minimum(1, 2 * np.abs(g - d)))
    want = ref.srgb_decode(want) if blend_space == "linear" else want
    np.testing.assert_allclose(out, want, atol=2e-5)
