"""Conversions a render makes, against OCIO's own transform applied to the stored values
(mutants of bary_comp/colour/convert.py and spaces.py that survived the rest of the suite:
docs/testing.md)."""

import numpy as np

from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.pipeline.runner import run_plan
from tests.imagefiles import read_file, write_sequence

LINEAR = "Linear Rec.709 (sRGB)"


def _ocio(pixels, src, dst):
    import OpenImageIO as oiio

    buf = oiio.ImageBufAlgo.colorconvert(oiio.ImageBuf(np.ascontiguousarray(pixels, np.float32)), src, dst)
    assert not buf.has_error, buf.geterror()
    return buf.get_pixels(oiio.FLOAT).astype(np.float64)


def _inputs(root, ext):
    rng = np.random.default_rng(31)
    stored = {}
    for label in ("T0", "T1", "W"):
        if ext == "png":
            stored[label] = rng.integers(0, 256, (3, 5, 3)).astype(np.uint8)
            write_sequence(root / label, label.lower(), {1: stored[label]})
        else:
            stored[label] = rng.random((3, 5, 3), dtype=np.float32)
            write_sequence(root / label, label.lower(), {1: stored[label]}, ext="exr", pixel_type="float")
    return stored


def _render(root, output, **options):
    plan = make_plan(
        *(str(root / k) for k in ("T0", "T1", "W")), str(root / output), RenderOptions(exr_type="float", **options)
    )
    return run_plan(plan)


def test_integer_inputs_declared_linear_blended_in_display_space(tmp_path):
    codes = _inputs(tmp_path, "png")
    summary = _render(
        tmp_path, "o.exr", blend_space="display", t0_colorspace=LINEAR, t1_colorspace=LINEAR, w_colorspace=LINEAR
    )
    assert summary.working_space.startswith("sRGB Encoded Rec.709")
    t0, t1, w = (_ocio(codes[k] / 255.0, LINEAR, "sRGB Encoded Rec.709 (sRGB)") for k in ("T0", "T1", "W"))
    display = t0 + np.clip(w, 0, 1) * (t1 - t0)
    # EXR outputs are scene-linear in the working primaries: the display blend decoded again.
    want = _ocio(display, "sRGB Encoded Rec.709 (sRGB)", LINEAR)
    np.testing.assert_allclose(read_file(tmp_path / "o.exr"), want, rtol=0, atol=2e-5)


def test_one_input_in_another_linear_space_is_converted_to_t1s(tmp_path):
    stored = _inputs(tmp_path, "exr")
    summary = _render(tmp_path, "o.exr", t0_colorspace="ACEScg")
    assert summary.working_space.startswith(LINEAR)
    t0 = _ocio(stored["T0"], "ACEScg", LINEAR)
    t1, w = (stored[k].astype(np.float64) for k in ("T1", "W"))
    np.testing.assert_allclose(read_file(tmp_path / "o.exr"), t0 + w * (t1 - t0), rtol=0, atol=2e-5)


def test_srgb_inputs_with_other_primaries_blend_in_their_own_linear_space(tmp_path):
    codes = _inputs(tmp_path, "png")
    space = "sRGB Encoded P3-D65"
    summary = _render(tmp_path, "o.exr", t0_colorspace=space, t1_colorspace=space, w_colorspace=space)
    assert summary.working_space.startswith("Linear P3-D65")
    t0, t1, w = (_ocio(codes[k] / 255.0, space, "Linear P3-D65") for k in ("T0", "T1", "W"))
    want = t0 + np.clip(w, 0, 1) * (t1 - t0)
    np.testing.assert_allclose(read_file(tmp_path / "o.exr"), want, rtol=0, atol=2e-5)


def test_file_primaries_on_either_side_convert_as_ocio_converts_the_same_primaries():
    from bary_comp.colour.config import LINEAR_REC709, load_config
    from bary_comp.colour.convert import conversion
    from bary_comp.colour.file_primaries import FilePrimaries

    cfg = load_config(None)
    # The P3-D65 primaries as the float32 values an EXR header stores (D65: no adaptation).
    p3 = (0.68, 0.32, 0.265, 0.69, 0.15, 0.06, 0.3127, 0.329)
    own = FilePrimaries(tuple(float(np.float32(c)) for c in p3)).name
    x = np.random.default_rng(5).random((4, 5, 3), dtype=np.float32) * 3 - 0.5
    np.testing.assert_allclose(conversion(cfg, own, LINEAR_REC709)(x), _ocio(x, "Linear P3-D65", LINEAR), atol=1e-5)
    np.testing.assert_allclose(conversion(cfg, LINEAR_REC709, own)(x), _ocio(x, LINEAR, "Linear P3-D65"), atol=1e-5)


def test_a_video_is_in_the_space_its_transfer_tag_names(tmp_path):
    """A Y'CbCr video has four notes (matrix, range, primaries, transfer): the reason is the last."""
    from bary_comp.colour.config import load_config
    from bary_comp.colour.spaces import detect_input_space
    from bary_comp.io.video_probe import read_video_props
    from tests.videofiles import write_video

    path = write_video(tmp_path / "v.mkv", "ffv1", "yuv444p", frames=2, trc=8)  # 8: linear in ITU-T H.273
    choice = detect_input_space(
        read_video_props(str(path), max_pixels=10**6), load_config(None), None, "--t1-colorspace"
    )
    assert (choice.name, choice.reason) == (LINEAR, "video transfer linear (tagged: scene-linear)")
