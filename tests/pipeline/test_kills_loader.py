"""What the loader hands the blend, through whole renders against numpy on the stored values
(mutants of bary_comp/pipeline/load.py that survived the rest of the suite: docs/testing.md)."""

import numpy as np
import pytest

from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.pipeline.runner import run_plan
from tests.imagefiles import read_file, write_sequence


def _render(root, frames: dict, **options):
    for label, pixels in frames.items():
        channels = ["R", "G", "B", "A"][: pixels.shape[2]]
        write_sequence(root / label, label.lower(), {1: pixels}, ext="exr", pixel_type="float", channels=channels)
    plan = make_plan(
        *(str(root / k) for k in ("T0", "T1", "W")), str(root / "o.exr"), RenderOptions(exr_type="float", **options)
    )
    summary = run_plan(plan)
    return read_file(root / "o.exr").astype(np.float64), summary


def test_unclamped_w_keeps_extrapolation_and_replaces_nan_and_inf(tmp_path):
    t0 = np.full((2, 3, 3), 0.25, np.float32)
    t1 = np.full((2, 3, 3), 0.75, np.float32)
    w = np.array(
        [
            [[np.nan, np.inf, -np.inf], [1.5, -0.5, 0.5], [0.1, 0.2, 0.3]],
            [[2.0, 0.0, 1.0], [0.7, 0.8, 0.9], [-1.0, 3.0, 0.4]],
        ],
        np.float32,
    )
    got, summary = _render(tmp_path, {"T0": t0, "T1": t1, "W": w}, clamp_w=False)
    weights = np.nan_to_num(w.astype(np.float64), nan=0.0, posinf=1.0, neginf=0.0)
    np.testing.assert_allclose(got, 0.25 + weights * 0.5, rtol=0, atol=1e-6)
    assert summary.nonfinite == {1: {"W": 3}}


def test_nonfinite_t0_and_t1_are_zero_and_counted(tmp_path):
    t0 = np.full((2, 2, 3), 0.5, np.float32)
    t1 = np.full((2, 2, 3), 1.0, np.float32)
    t0[0, 0] = (np.nan, np.inf, -np.inf)
    t1[1, 1, 2] = -np.inf
    w = np.full((2, 2, 3), 0.25, np.float32)
    got, summary = _render(tmp_path, {"T0": t0, "T1": t1, "W": w})
    clean0 = np.where(np.isfinite(t0), t0, 0).astype(np.float64)
    clean1 = np.where(np.isfinite(t1), t1, 0).astype(np.float64)
    np.testing.assert_allclose(got, clean0 + 0.25 * (clean1 - clean0), rtol=0, atol=1e-6)
    assert summary.nonfinite == {1: {"T0": 3, "T1": 1}}


def test_alpha_of_t0_blends_with_the_mean_of_w_and_ws_own_alpha_is_ignored(tmp_path):
    rng = np.random.default_rng(8)
    t0 = rng.random((3, 4, 4), dtype=np.float32)
    t0[..., 3] = rng.uniform(0.1, 0.9, (3, 4))  # alpha neither 0 nor 1
    t1 = rng.random((3, 4, 3), dtype=np.float32)  # no alpha: counts as 1
    w = rng.random((3, 4, 4), dtype=np.float32)
    w[..., 0] *= 0.2  # channels that differ
    w[..., 3] = 0.05  # W's alpha: never a weight
    got, _ = _render(tmp_path, {"T0": t0, "T1": t1, "W": w})
    t0d, t1d, wd = (a.astype(np.float64) for a in (t0, t1, w))
    assert got.shape == (3, 4, 4)
    np.testing.assert_allclose(got[..., :3], t0d[..., :3] + wd[..., :3] * (t1d - t0d[..., :3]), rtol=0, atol=1e-6)
    mean_w = wd[..., :3].mean(axis=2)
    np.testing.assert_allclose(got[..., 3], t0d[..., 3] + mean_w * (1.0 - t0d[..., 3]), rtol=0, atol=1e-6)


@pytest.mark.parametrize("bits", [8, 16])
def test_integer_alpha_is_normalised_not_srgb_decoded(tmp_path, bits):
    dtype, top = (np.uint8, 255) if bits == 8 else (np.uint16, 65535)
    rng = np.random.default_rng(bits)
    frames = {}
    for label in ("T0", "T1", "W"):
        frames[label] = rng.integers(0, top + 1, (3, 5, 4 if label != "W" else 3)).astype(dtype)
    for label, pixels in frames.items():
        write_sequence(tmp_path / label, label.lower(), {1: pixels}, ext="png")
    plan = make_plan(
        *(str(tmp_path / k) for k in ("T0", "T1", "W")), str(tmp_path / "o.exr"), RenderOptions(exr_type="float")
    )
    run_plan(plan)
    got = read_file(tmp_path / "o.exr").astype(np.float64)
    a0, a1 = (frames[k][..., 3] / top for k in ("T0", "T1"))
    w = frames["W"] / top
    w_lin = np.where(w <= 0.04045, w / 12.92, ((w + 0.055) / 1.055) ** 2.4)
    np.testing.assert_allclose(got[..., 3], a0 + w_lin.mean(axis=2) * (a1 - a0), rtol=0, atol=1e-5)


def test_grey_t0_with_alpha_is_spread_to_a_colour_w(tmp_path):
    rng = np.random.default_rng(9)
    t0 = rng.random((3, 4, 2), dtype=np.float32)  # Y, A
    t1 = rng.random((3, 4, 3), dtype=np.float32)
    w = rng.random((3, 4, 3), dtype=np.float32)
    write_sequence(tmp_path / "T0", "t0", {1: t0}, ext="exr", pixel_type="float", channels=["Y", "A"])
    for label, pixels in (("T1", t1), ("W", w)):
        write_sequence(tmp_path / label, label.lower(), {1: pixels}, ext="exr", pixel_type="float")
    plan = make_plan(
        *(str(tmp_path / k) for k in ("T0", "T1", "W")), str(tmp_path / "o.exr"), RenderOptions(exr_type="float")
    )
    run_plan(plan)
    got = read_file(tmp_path / "o.exr").astype(np.float64)
    y0, a0 = t0[..., :1].astype(np.float64), t0[..., 1].astype(np.float64)
    wd = w.astype(np.float64)
    assert got.shape == (3, 4, 4)
    np.testing.assert_allclose(got[..., :3], y0 + wd * (t1 - y0), rtol=0, atol=1e-6)
    np.testing.assert_allclose(got[..., 3], a0 + wd.mean(axis=2) * (1.0 - a0), rtol=0, atol=1e-6)


def _ocio(pixels: np.ndarray, src: str, dst: str) -> np.ndarray:
    """OCIO's own conversion of stored values (OpenImageIO's built-in config)."""
    import OpenImageIO as oiio

    buf = oiio.ImageBufAlgo.colorconvert(oiio.ImageBuf(np.ascontiguousarray(pixels, np.float32)), src, dst)
    assert not buf.has_error, buf.geterror()
    return buf.get_pixels(oiio.FLOAT).astype(np.float64)


@pytest.mark.parametrize("ext", ["png", "exr"])
def test_working_space_converts_colour_and_leaves_alpha(tmp_path, ext):
    rng = np.random.default_rng(12)
    stored = {}
    for label in ("T0", "T1", "W"):
        c = 3 if label == "W" else 4
        if ext == "png":
            pixels = rng.integers(0, 256, (3, 4, c)).astype(np.uint8)
        else:
            pixels = rng.random((3, 4, c), dtype=np.float32)
        stored[label] = pixels
        # Straight alpha stored as given (OpenImageIO would otherwise un-premultiply on write).
        kind = {"pixel_type": "float"} if ext == "exr" else {"attrs": (("oiio:UnassociatedAlpha", 1),)}
        write_sequence(tmp_path / label, label.lower(), {1: pixels}, ext=ext, channels=["R", "G", "B", "A"][:c], **kind)
    plan = make_plan(
        *(str(tmp_path / k) for k in ("T0", "T1", "W")),
        str(tmp_path / "o.exr"),
        RenderOptions(exr_type="float", working_space="ACEScg"),
    )
    run_plan(plan)
    got = read_file(tmp_path / "o.exr").astype(np.float64)
    src = "sRGB Encoded Rec.709 (sRGB)" if ext == "png" else "Linear Rec.709 (sRGB)"
    values = {k: v / 255.0 if ext == "png" else v.astype(np.float64) for k, v in stored.items()}
    t0, t1, w = (_ocio(values[k][..., :3], src, "ACEScg") for k in ("T0", "T1", "W"))
    w = np.clip(w, 0, 1)
    a0, a1 = values["T0"][..., 3], values["T1"][..., 3]
    np.testing.assert_allclose(got[..., :3], t0 + w * (t1 - t0), rtol=0, atol=2e-5)
    np.testing.assert_allclose(got[..., 3], a0 + w.mean(axis=2) * (a1 - a0), rtol=0, atol=2e-5)
