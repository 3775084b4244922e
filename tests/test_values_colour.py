"""Colour options through whole renders, each against OCIO's own transform applied directly.

``--working-space``, ``--t0/--t1/--w-colorspace`` and ``--display/--view``: the expected values
convert the values stored in the input files with OpenImageIO's ``colorconvert`` and
``ociodisplay`` (the OCIO built into OpenImageIO), blend them with numpy and compare with the
output read back.
"""

import numpy as np
import pytest

from bary_comp.colour.config import LINEAR_REC709, SRGB
from tests.imagefiles import write_file
from tests.values_refs import (
    blend,
    codes,
    ocio_convert,
    ocio_display,
    read_back,
    read_codes,
    render,
    smooth,
    spec_of,
    srgb_decode,
)

SIZE = (16, 20)
DISPLAY = "sRGB - Display"
VIEW = "ACES 2.0 - SDR 100 nits (Rec.709)"


def _exr_inputs(root):
    """Float EXR T0, T1 (HDR values) and W (three different channels), as stored."""
    values = {
        "t0": smooth((*SIZE, 3), 30, high=2.0),
        "t1": smooth((*SIZE, 3), 31, high=3.0),
        "w": np.stack(
            [
                smooth((*SIZE, 1), 32)[..., 0],
                1 - smooth((*SIZE, 1), 33)[..., 0],
                np.linspace(0.05, 0.95, SIZE[1])[None, :].repeat(SIZE[0], 0),
            ],
            axis=2,
        ),
    }
    for name, v in values.items():
        values[name] = v.astype(np.float32)
        write_file(root / f"{name}.exr", values[name], pixel_type="float")
    return values


def _args(root, ext="exr"):
    return [root / f"t0.{ext}", root / f"t1.{ext}", root / f"w.{ext}"]


def test_working_space_to_exr(tmp_path):
    """Linear Rec.709 inputs blended in ACEScg: each input (W too) converted by OCIO, W clamped,
    and the EXR written in ACEScg."""
    v = _exr_inputs(tmp_path)
    render(*_args(tmp_path), "-o", tmp_path / "c.exr", "--exr-type", "float", "--working-space", "ACEScg")
    to_ap1 = {k: ocio_convert(x, LINEAR_REC709, "ACEScg") for k, x in v.items()}
    expected = blend(to_ap1["t0"], to_ap1["t1"], np.clip(to_ap1["w"], 0, 1))
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), expected, rtol=1e-5, atol=1e-6)
    import OpenImageIO as oiio

    spec = spec_of(tmp_path / "c.exr")
    assert oiio.ColorConfig().resolve(spec.getattribute("oiio:ColorSpace")) == "ACEScg"
    # Readers that know no OCIO names need the primaries: ACES AP1 with the ACES white (S-2014-004).
    ap1 = (0.713, 0.293, 0.165, 0.830, 0.128, 0.044, 0.32168, 0.33767)
    np.testing.assert_allclose(spec.getattribute("chromaticities"), ap1, atol=1e-5)
    # The blend in AP1 differs from the blend in Rec.709 primaries by more than the tolerance.
    in_709 = ocio_convert(blend(v["t0"], v["t1"], v["w"]), LINEAR_REC709, "ACEScg")
    assert np.abs(in_709 - expected).max() > 1e-2


@pytest.mark.parametrize("bits", [8, 16])
def test_working_space_to_srgb_png(tmp_path, bits):
    """The ACEScg composite to an sRGB PNG through OCIO's ACEScg -> sRGB conversion."""
    v = _exr_inputs(tmp_path)
    render(*_args(tmp_path), "-o", tmp_path / "c.png", "--working-space", "ACEScg", "--bit-depth", bits)
    to_ap1 = {k: ocio_convert(x, LINEAR_REC709, "ACEScg") for k, x in v.items()}
    composite = blend(to_ap1["t0"], to_ap1["t1"], np.clip(to_ap1["w"], 0, 1))
    expected = codes(ocio_convert(composite, "ACEScg", SRGB), bits)
    got = read_codes(tmp_path / "c.png").astype(np.float64)
    assert np.abs(got - expected).max() <= 1
    assert np.mean(got == expected) > 0.98


def test_input_colour_spaces_that_disagree(tmp_path):
    """T0 declared ACEScg, T1 linear Rec.709, W raw numbers: the blend is in T1's primaries, T0
    converted by OCIO, W taken as stored (not converted, channels that differ kept apart)."""
    v = _exr_inputs(tmp_path)
    out = render(
        *_args(tmp_path),
        "-o",
        tmp_path / "c.exr",
        "--exr-type",
        "float",
        "--json",
        "--t0-colorspace",
        "ACEScg",
        "--t1-colorspace",
        LINEAR_REC709,
        "--w-colorspace",
        "Raw",
    )
    assert "Linear Rec.709" in out
    expected = blend(ocio_convert(v["t0"], "ACEScg", LINEAR_REC709), v["t1"], v["w"])
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), expected, rtol=1e-5, atol=1e-6)


def test_w_colorspace_decodes_w(tmp_path):
    """W stored sRGB-encoded in a float EXR (``--w-colorspace`` sRGB): decoded before the blend."""
    v = _exr_inputs(tmp_path)
    render(*_args(tmp_path), "-o", tmp_path / "c.exr", "--exr-type", "float", "--w-colorspace", SRGB)
    expected = blend(v["t0"], v["t1"], srgb_decode(v["w"]))
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), expected, rtol=1e-5, atol=1e-6)


def test_png_input_declared_in_another_space(tmp_path):
    """8-bit PNGs declared 'sRGB Encoded AP1' (a T0/T1 colour space other than their convention):
    decoded through OCIO from the codes, blended in ACEScg (their own primaries)."""
    rng = np.random.default_rng(5)
    stored = {}
    for name in ("t0", "t1", "w"):
        stored[name] = rng.integers(0, 256, size=(*SIZE, 3)).astype(np.uint8)
        write_file(tmp_path / f"{name}.png", stored[name])
    ap1 = "sRGB Encoded AP1"
    render(
        *_args(tmp_path, "png"),
        "-o",
        tmp_path / "c.exr",
        "--exr-type",
        "float",
        "--t0-colorspace",
        ap1,
        "--t1-colorspace",
        ap1,
        "--w-colorspace",
        ap1,
    )
    lin = {k: ocio_convert(x / 255.0, ap1, "ACEScg") for k, x in stored.items()}
    expected = blend(lin["t0"], lin["t1"], np.clip(lin["w"], 0, 1))
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), expected, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize(
    "name, options, bits",
    [
        ("c.png", [], 8),
        ("c.png", ["--bit-depth", "16"], 16),
        ("c.tif", ["--bit-depth", "16"], 16),
    ],
)
def test_display_view(tmp_path, name, options, bits):
    """``--display/--view``: OCIO's display/view transform of the linear composite, to codes."""
    v = _exr_inputs(tmp_path)
    render(*_args(tmp_path), "-o", tmp_path / name, "--display", DISPLAY, "--view", VIEW, *options)
    shown = ocio_display(blend(v["t0"], v["t1"], v["w"]), LINEAR_REC709, DISPLAY, VIEW)
    expected = codes(shown, bits)
    got = read_codes(tmp_path / name).astype(np.float64)
    assert np.abs(got - expected).max() <= 1
    assert np.mean(got == expected) > 0.98
    # The view's tone curve is not the plain sRGB encoding the test would otherwise accept.
    assert np.abs(codes(ocio_convert(blend(v["t0"], v["t1"], v["w"]), LINEAR_REC709, SRGB), bits) - expected).max() > 2


def test_display_view_from_another_working_space(tmp_path):
    """With ``--working-space ACEScg`` the view starts from the ACEScg composite."""
    v = _exr_inputs(tmp_path)
    render(
        *_args(tmp_path), "-o", tmp_path / "c.png", "--working-space", "ACEScg", "--display", DISPLAY, "--view", VIEW
    )
    to_ap1 = {k: ocio_convert(x, LINEAR_REC709, "ACEScg") for k, x in v.items()}
    composite = blend(to_ap1["t0"], to_ap1["t1"], np.clip(to_ap1["w"], 0, 1))
    expected = codes(ocio_display(composite, "ACEScg", DISPLAY, VIEW), 8)
    got = read_codes(tmp_path / "c.png").astype(np.float64)
    assert np.abs(got - expected).max() <= 1
    assert np.mean(got == expected) > 0.98


def test_display_view_of_a_display_blend(tmp_path):
    """``--blend-space display`` blends sRGB-encoded values; the view takes their linear values."""
    v = _exr_inputs(tmp_path)
    render(*_args(tmp_path), "-o", tmp_path / "c.png", "--blend-space", "display", "--display", DISPLAY, "--view", VIEW)
    encoded = {k: ocio_convert(x, LINEAR_REC709, SRGB) for k, x in v.items()}
    composite = blend(encoded["t0"], encoded["t1"], np.clip(encoded["w"], 0, 1))
    expected = codes(ocio_display(ocio_convert(composite, SRGB, LINEAR_REC709), LINEAR_REC709, DISPLAY, VIEW), 8)
    got = read_codes(tmp_path / "c.png").astype(np.float64)
    assert np.abs(got - expected).max() <= 1
    assert np.mean(got == expected) > 0.98
