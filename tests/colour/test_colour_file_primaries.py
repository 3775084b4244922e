"""Spaces of a file's own primaries (bary_comp.colour.file_primaries), against OCIO and numpy."""

import numpy as np
import pytest

from bary_comp.colour.config import LINEAR_REC709, SRGB, load_config
from bary_comp.colour.convert import conversion, display_view_kernel
from bary_comp.colour.file_primaries import FilePrimaries, check
from bary_comp.colour.transfer import linear_to_srgb
from tests.values_refs import ocio_display

PROPHOTO = (0.7347, 0.2653, 0.1596, 0.8404, 0.0366, 0.0001, 0.3457, 0.3585)
SPECIALS = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 1e30, -1e-30], np.float32)


def _stored(chroma):
    return tuple(float(np.float32(c)) for c in chroma)


def test_the_name_gives_back_the_stored_values():
    own = FilePrimaries(_stored((0.7347, 0.2653, 0.1596, 0.8404, 0.0366, 1e-4, 1 / 3, 0.3585)))
    assert FilePrimaries.parse(own.name) == own
    assert own.name.startswith("Linear (EXR chromaticities r=0.7347,0.2653 ")


@pytest.mark.parametrize("name", [LINEAR_REC709, SRGB, "ACEScg", "Raw", "Linear (EXR chromaticities r=1,2)"])
def test_other_names_are_no_file_primaries(name):
    assert FilePrimaries.parse(name) is None


@pytest.mark.parametrize("space", ["Linear P3-D65", "Linear AdobeRGB", "Linear Rec.2020", "ACEScg", "ACES2065-1"])
def test_the_matrix_agrees_with_ocio_for_the_config_spaces(space):
    """The same primaries as a config space (D60 whites included: OCIO's built-in transforms
    adapt with Bradford too) convert as OCIO converts that space, both ways."""
    cfg = load_config(None)
    own = FilePrimaries(cfg.exact_chromaticities(space)).name
    x = np.random.default_rng(1).random((4, 5, 3), dtype=np.float32) * 3 - 0.5
    np.testing.assert_allclose(
        conversion(cfg, own, LINEAR_REC709)(x), conversion(cfg, space, LINEAR_REC709)(x), atol=1e-6
    )
    np.testing.assert_allclose(
        conversion(cfg, LINEAR_REC709, own)(x), conversion(cfg, LINEAR_REC709, space)(x), atol=1e-6
    )
    # To sRGB: the matrix to linear Rec.709, then the compositor's sRGB curve.
    np.testing.assert_array_equal(conversion(cfg, own, SRGB)(x), linear_to_srgb(conversion(cfg, own, LINEAR_REC709)(x)))


def test_a_space_of_file_primaries_is_linear_colour_not_data():
    cfg = load_config(None)
    own = FilePrimaries(_stored(PROPHOTO)).name
    assert cfg.is_linear(own) and not cfg.is_data(own)
    assert cfg.exact_chromaticities(own) == _stored(PROPHOTO)
    assert not cfg.equivalent(own, LINEAR_REC709)
    assert conversion(cfg, own, own).kernel is None
    assert conversion(cfg, own, "Raw").kernel is None


def test_grey_is_converted_as_r_g_b_and_read_back_from_r():
    cfg = load_config(None)
    conv = conversion(cfg, FilePrimaries(_stored(PROPHOTO)).name, LINEAR_REC709)
    grey = np.random.default_rng(2).random((3, 4, 1), dtype=np.float32)
    out = conv(grey)
    assert out.shape == (3, 4, 1) and out.dtype == np.float32
    np.testing.assert_allclose(out, conv(np.repeat(grey, 3, axis=2))[:, :, :1], rtol=1e-6)


def test_special_values_pass_through_without_warnings():
    """NaN/Inf stay non-finite (the loader's NaN policy replaces them), finite pixels stay finite."""
    conv = conversion(load_config(None), FilePrimaries(_stored(PROPHOTO)).name, LINEAR_REC709)
    x = np.zeros((len(SPECIALS), 1, 3), np.float32)
    x[:, 0, 0] = SPECIALS
    out = conv(x)
    assert out.dtype == np.float32
    bad = ~np.isfinite(SPECIALS) | (np.abs(SPECIALS) > 1e29)  # 1e30 times a coefficient over 1 is still finite
    assert np.array_equal(~np.isfinite(out).all(axis=(1, 2)), ~np.isfinite(SPECIALS))
    assert np.isfinite(out[~bad]).all()


def test_display_view_from_file_primaries_goes_through_linear_rec709():
    cfg = load_config(None)
    own = FilePrimaries(_stored(PROPHOTO)).name
    display, view = "sRGB - Display", "ACES 2.0 - SDR 100 nits (Rec.709)"
    x = np.random.default_rng(3).random((4, 5, 3), dtype=np.float32)
    lin = conversion(cfg, own, LINEAR_REC709)(x)
    expected = ocio_display(lin, LINEAR_REC709, display, view)
    np.testing.assert_allclose(display_view_kernel(cfg, own, display, view)(x), expected, atol=1e-6)


@pytest.mark.parametrize(
    "chroma, why",
    [
        ((0.2, 0.2, 0.4, 0.4, 0.6, 0.6, 0.3127, 0.329), "matrix"),  # collinear primaries
        ((0.64, 0.0, 0.3, 0.6, 0.15, 0.06, 0.3127, 0.329), "y = 0"),
        ((0.64, 0.33, 0.3, 0.6, 0.15, 0.06, 0.3127, -0.329), "negative"),
        ((0.64, 0.33, 0.3, 0.6, 0.15, 0.06, float("nan"), 0.329), "finite"),
    ],
)
def test_unusable_chromaticities_are_named(chroma, why):
    problem = check(chroma)
    assert problem is not None and why in problem
    assert check(PROPHOTO) is None
