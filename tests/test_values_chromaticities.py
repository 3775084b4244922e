"""EXR chromaticities that no OCIO space has: converted by a matrix, checked against numpy.

The reference matrix is derived here from the xy coordinates stored in the file: the normalised
primary matrix (SMPTE RP 177) of each set of primaries and a Bradford adaptation between their
whites, written out in numpy, without the code under test and without colour-science.
"""

import json

import numpy as np
import OpenImageIO as oiio
import pytest
from typer.testing import CliRunner

from bary_comp.cli.tools import tools_app
from bary_comp.colour.config import LINEAR_REC709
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
    srgb_encode,
)

SIZE = (12, 10)
REC709 = (0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290)
UNMATCHED = {
    "ProPhoto RGB (D50)": (0.7347, 0.2653, 0.1596, 0.8404, 0.0366, 0.0001, 0.3457, 0.3585),
    "DCI-P3 (DCI white)": (0.680, 0.320, 0.265, 0.690, 0.150, 0.060, 0.314, 0.351),
    "made up": (0.66, 0.31, 0.25, 0.72, 0.14, 0.07, 0.3, 0.32),
}
# Linear spaces of the built-in OCIO config, matched by their chromaticities.
MATCHED = {
    "Linear P3-D65": (0.680, 0.320, 0.265, 0.690, 0.150, 0.060, 0.3127, 0.3290),
    "Linear AdobeRGB": (0.64, 0.33, 0.21, 0.71, 0.15, 0.06, 0.3127, 0.3290),
}
_BRADFORD = np.array([[0.8951, 0.2664, -0.1614], [-0.7502, 1.7135, 0.0367], [0.0389, -0.0685, 1.0296]])


def _stored(chroma):
    """The chromaticities as the EXR header stores them (float32)."""
    return tuple(float(np.float32(c)) for c in chroma)


def _xyz(x, y):
    return np.array([x / y, 1.0, (1 - x - y) / y])


def _rgb_to_xyz(chroma):
    prim = np.stack([_xyz(*chroma[i : i + 2]) for i in (0, 2, 4)], axis=1)
    return prim * np.linalg.solve(prim, _xyz(*chroma[6:]))


def _reference(src, dst):
    """RGB (src primaries) -> XYZ -> Bradford from src's white to dst's -> RGB (dst primaries)."""
    src, dst = _stored(src), _stored(dst)
    cone_src, cone_dst = _BRADFORD @ _xyz(*src[6:]), _BRADFORD @ _xyz(*dst[6:])
    cat = np.linalg.inv(_BRADFORD) @ np.diag(cone_dst / cone_src) @ _BRADFORD
    return np.linalg.inv(_rgb_to_xyz(dst)) @ cat @ _rgb_to_xyz(src)


def _apply(matrix, rgb):
    return (rgb.astype(np.float64) @ matrix.T).astype(np.float32)


def _chroma_attr(chroma):
    return lambda spec: spec.attribute("chromaticities", oiio.TypeDesc("float[8]"), tuple(chroma))


def _write(root, name, values, chroma=None):
    edit = _chroma_attr(chroma) if chroma else None
    return write_file(root / f"{name}.exr", values, pixel_type="float", spec_edit=edit)


def _inputs(root, t0_chroma=None, t1_chroma=None):
    values = {
        "t0": smooth((*SIZE, 3), 40, high=2.0),
        "t1": smooth((*SIZE, 3), 41, high=3.0),
        "w": smooth((*SIZE, 3), 42),
    }
    values = {k: v.astype(np.float32) for k, v in values.items()}
    _write(root, "t0", values["t0"], t0_chroma)
    _write(root, "t1", values["t1"], t1_chroma)
    _write(root, "w", values["w"])
    return values


def _summary(output: str) -> dict:
    return json.JSONDecoder().raw_decode(output[output.index("{") :])[0]  # the summary line follows


def _args(root):
    return [root / "t0.exr", root / "t1.exr", root / "w.exr"]


@pytest.mark.parametrize("name", sorted(UNMATCHED))
def test_unmatched_t0_converted_to_t1s_primaries(tmp_path, name):
    """T0 in primaries no config space has, T1 and W in linear Rec.709 (the convention): the
    blend is in T1's primaries, T0 goes through the Bradford-adapted matrix."""
    v = _inputs(tmp_path, t0_chroma=UNMATCHED[name])
    out = render(*_args(tmp_path), "-o", tmp_path / "c.exr", "--exr-type", "float", "--json")
    t0 = _apply(_reference(UNMATCHED[name], REC709), v["t0"])
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), blend(t0, v["t1"], v["w"]), rtol=2e-5, atol=2e-6)
    summary = _summary(out)
    assert "no space of the OCIO config" in summary["input_spaces"]["T0"]
    assert summary["working_space"].startswith(LINEAR_REC709)
    assert [n for n in summary["notes"] if "Bradford" in n and n.startswith("T0 to the working space")]
    assert "T0 in the file's own primaries (colour-science matrix" in out  # the summary line


@pytest.mark.parametrize("name", sorted(UNMATCHED))
def test_unmatched_t1_sets_the_working_primaries(tmp_path, name):
    """T1 in unmatched primaries: the blend is in them (T1's primaries when the inputs disagree),
    T0 and W are converted to them, and the EXR says so in its chromaticities attribute."""
    v = _inputs(tmp_path, t1_chroma=UNMATCHED[name])
    render(*_args(tmp_path), "-o", tmp_path / "c.exr", "--exr-type", "float")
    to_t1 = _reference(REC709, UNMATCHED[name])
    expected = blend(_apply(to_t1, v["t0"]), v["t1"], np.clip(_apply(to_t1, v["w"]), 0, 1))
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), expected, rtol=2e-5, atol=2e-6)
    written = spec_of(tmp_path / "c.exr").getattribute("chromaticities")
    np.testing.assert_array_equal(np.float32(written), np.float32(UNMATCHED[name]))


def test_linear_outputs_without_chromaticities_are_written_in_rec709(tmp_path):
    """Float TIFF (like HDR) has no field for the primaries: a composite in the file's primaries
    is written in linear Rec.709, which is what it is read as."""
    chroma = UNMATCHED["made up"]
    v = _inputs(tmp_path, t1_chroma=chroma)
    render(*_args(tmp_path), "-o", tmp_path / "c.tif", "--bit-depth", "32")
    to_t1 = _reference(REC709, chroma)
    comp = blend(_apply(to_t1, v["t0"]), v["t1"], np.clip(_apply(to_t1, v["w"]), 0, 1))
    expected = _apply(_reference(chroma, REC709), comp)
    np.testing.assert_allclose(read_back(tmp_path / "c.tif"), expected, rtol=2e-5, atol=2e-6)


def test_inputs_that_share_unmatched_primaries_are_not_converted(tmp_path):
    chroma = UNMATCHED["made up"]
    values = {k: smooth((*SIZE, 3), s).astype(np.float32) for k, s in (("t0", 50), ("t1", 51), ("w", 52))}
    for k, x in values.items():
        _write(tmp_path, k, x, chroma)
    render(*_args(tmp_path), "-o", tmp_path / "c.exr", "--exr-type", "float")
    # Only the float32 blend's rounding: any matrix would move values by far more.
    np.testing.assert_allclose(
        read_back(tmp_path / "c.exr"), blend(values["t0"], values["t1"], values["w"]), rtol=1e-6, atol=1e-7
    )
    assert spec_of(tmp_path / "c.exr").getattribute("chromaticities") is not None


def test_unmatched_working_primaries_to_srgb_png(tmp_path):
    """A display output from a working space of the file's primaries: matrix to Rec.709, then
    the sRGB curve."""
    chroma = UNMATCHED["ProPhoto RGB (D50)"]
    v = _inputs(tmp_path, t1_chroma=chroma)
    render(*_args(tmp_path), "-o", tmp_path / "c.png", "--bit-depth", "16")
    to_t1 = _reference(REC709, chroma)
    comp = blend(_apply(to_t1, v["t0"]), v["t1"], np.clip(_apply(to_t1, v["w"]), 0, 1))
    expected = codes(srgb_encode(_apply(_reference(chroma, REC709), comp)), 16)
    assert np.abs(read_codes(tmp_path / "c.png") - expected).max() <= 1


def test_unmatched_working_primaries_through_a_display_view(tmp_path):
    """``--display/--view`` from a working space of the file's primaries: the matrix to linear
    Rec.709, then OCIO's view."""
    chroma = UNMATCHED["DCI-P3 (DCI white)"]
    v = _inputs(tmp_path, t1_chroma=chroma)
    display, view = "sRGB - Display", "ACES 2.0 - SDR 100 nits (Rec.709)"
    render(*_args(tmp_path), "-o", tmp_path / "c.png", "--display", display, "--view", view)
    to_t1 = _reference(REC709, chroma)
    comp = blend(_apply(to_t1, v["t0"]), v["t1"], np.clip(_apply(to_t1, v["w"]), 0, 1))
    expected = codes(ocio_display(_apply(_reference(chroma, REC709), comp), LINEAR_REC709, display, view), 8)
    got = read_codes(tmp_path / "c.png").astype(np.float64)
    assert np.abs(got - expected).max() <= 1
    assert np.mean(got == expected) > 0.98


def test_display_blend_of_unmatched_primaries(tmp_path):
    """``--blend-space display``: no sRGB-encoded space has the file's primaries, so the blend is
    in sRGB (Rec.709), as for any other primaries without one; T1 reaches it through the matrix."""
    chroma = UNMATCHED["made up"]
    v = _inputs(tmp_path, t1_chroma=chroma)
    out = render(
        *_args(tmp_path), "-o", tmp_path / "c.exr", "--exr-type", "float", "--blend-space", "display", "--json"
    )
    # The matrix takes some of T1 out of the Rec.709 gamut: the sRGB curve extended to negatives
    # by odd symmetry, as the compositor's is.
    encode = lambda x: np.sign(x) * srgb_encode(np.abs(x))  # noqa: E731
    decode = lambda x: np.sign(x) * srgb_decode(np.abs(x))  # noqa: E731
    encoded = {k: encode(x) for k, x in v.items()}
    encoded["t1"] = encode(_apply(_reference(chroma, REC709), v["t1"]))
    assert (encoded["t1"] < 0).any()
    expected = decode(blend(encoded["t0"], encoded["t1"], np.clip(encoded["w"], 0, 1)))
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), expected, rtol=1e-4, atol=1e-5)
    assert _summary(out)["working_space"].startswith("sRGB Encoded Rec.709")


@pytest.mark.parametrize("space", sorted(MATCHED))
def test_chromaticities_of_a_config_space_go_through_ocio(tmp_path, space):
    """Chromaticities that a config space has: that space, converted by OCIO as before."""
    v = _inputs(tmp_path, t0_chroma=MATCHED[space])
    out = render(*_args(tmp_path), "-o", tmp_path / "c.exr", "--exr-type", "float", "--json")
    t0 = ocio_convert(v["t0"], space, LINEAR_REC709)
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), blend(t0, v["t1"], v["w"]), rtol=1e-5, atol=1e-6)
    summary = _summary(out)
    assert summary["input_spaces"]["T0"].startswith(space)
    assert "Bradford" not in out


def test_nan_and_inf_through_the_matrix(tmp_path):
    """NaN/Inf in a T0 of unmatched primaries: written as 0 in T0 (the NaN policy), counted,
    and the other pixels converted as usual."""
    chroma = UNMATCHED["made up"]
    v = _inputs(tmp_path)
    t0 = v["t0"].copy()
    t0[1, 2, 0], t0[3, 4, 1], t0[5, 6, 2] = np.nan, np.inf, -np.inf
    _write(tmp_path, "t0", t0, chroma)
    out = render(*_args(tmp_path), "-o", tmp_path / "c.exr", "--exr-type", "float", "--json")
    converted = _apply(_reference(chroma, REC709), np.nan_to_num(t0, nan=0, posinf=0, neginf=0))
    bad = ~np.isfinite(t0).all(axis=2)
    converted[bad] = 0.0  # the product spreads a pixel's NaN/Inf to all its channels
    got = read_back(tmp_path / "c.exr")
    assert np.isfinite(got).all()
    np.testing.assert_allclose(got, blend(converted, v["t1"], v["w"]), rtol=2e-5, atol=2e-6)
    summary = _summary(out)
    assert summary["nonfinite"] == {"1": {"T0": 9}}


def test_unusable_chromaticities_are_refused(tmp_path):
    """Collinear primaries give no matrix: an error naming the file, exit 2, no output."""
    _inputs(tmp_path, t0_chroma=(0.2, 0.2, 0.4, 0.4, 0.6, 0.6, 0.3127, 0.329))
    result = CliRunner().invoke(tools_app, ["inspect", *map(str, _args(tmp_path))])
    assert result.exit_code == 2, result.output
    assert "t0.exr" in result.output and "chromaticities" in result.output
    assert "Traceback" not in result.output


def test_inspect_names_the_primaries_and_the_matrix(tmp_path):
    chroma = UNMATCHED["ProPhoto RGB (D50)"]
    _inputs(tmp_path, t0_chroma=chroma)
    result = CliRunner().invoke(tools_app, ["inspect", *map(str, _args(tmp_path)), "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    t0 = report["inputs"]["T0"]
    np.testing.assert_allclose(t0["file"]["chromaticities"], _stored(chroma))
    assert "no space of the OCIO config" in t0["colour_space"]["reason"]
    assert "Bradford" in t0["colour_space"]["reason"]
    spaces = report["render"]["input_spaces"]
    np.testing.assert_allclose(np.array(spaces["T0"]["matrix"]), _reference(chroma, REC709), atol=2e-6)
    assert spaces["T1"]["matrix"] is None and spaces["W"]["matrix"] is None
    assert any(n.startswith("T0 to the working space") and "Bradford" in n for n in report["render"]["notes"])
