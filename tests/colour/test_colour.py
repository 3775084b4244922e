import numpy as np
import pytest

from bary_comp.colour.config import LINEAR_REC709, SRGB, load_config
from bary_comp.colour.convert import conversion
from bary_comp.colour.primaries import rgb_to_xyz
from bary_comp.colour.spaces import SpaceChoice, choose_working_space, detect_input_space
from bary_comp.colour.transfer import decode_lut, linear_to_srgb, linear_to_srgb_uint8, srgb_to_linear
from bary_comp.errors import UsageError
from bary_comp.io.probe import read_props
from tests.imagefiles import srgb_decode, srgb_encode, write_file

GRID = np.linspace(-0.5, 4.0, 2001, dtype=np.float32)


def test_srgb_matches_colour_science():
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message='"Matplotlib" related API')
        import colour

    x = np.linspace(0, 1, 1001)
    np.testing.assert_allclose(srgb_to_linear(x.astype(np.float32)), colour.models.eotf_sRGB(x), atol=2e-6)
    np.testing.assert_allclose(linear_to_srgb(x.astype(np.float32)), colour.models.eotf_inverse_sRGB(x), atol=2e-6)


def test_srgb_round_trip_including_hdr_and_negatives():
    np.testing.assert_allclose(srgb_to_linear(linear_to_srgb(GRID)), GRID, rtol=1e-5, atol=1e-6)


def test_srgb_matches_ocio_in_oiio():
    import OpenImageIO as oiio

    x = np.linspace(0, 1, 64 * 3, dtype=np.float32).reshape(8, 8, 3)
    buf = oiio.ImageBufAlgo.colorconvert(oiio.ImageBuf(x), "lin_rec709", "srgb_tx")
    np.testing.assert_allclose(linear_to_srgb(x), buf.get_pixels(oiio.FLOAT), atol=2e-5)


@pytest.mark.parametrize("special", [np.nan, np.inf, -np.inf])
def test_transfer_kernels_keep_specials_without_warnings(special):
    x = np.array([0.5, special], np.float32)
    for fn in (srgb_to_linear, linear_to_srgb):
        y = fn(x)
        assert np.isfinite(y[0])
        assert np.isnan(y[1]) if np.isnan(special) else np.isinf(y[1])
    codes = linear_to_srgb_uint8(x)
    assert codes.dtype == np.uint8


def test_decode_lut_is_exact_for_8_and_16_bit():
    for bits in (8, 16):
        codes = np.arange(2**bits)
        np.testing.assert_allclose(decode_lut(bits, True), srgb_decode(codes / (2**bits - 1)), atol=1e-6)
        np.testing.assert_allclose(decode_lut(bits, False), codes / (2**bits - 1), atol=1e-7)


def test_uint8_encoder_is_within_rounding_of_exact():
    x = np.linspace(0, 1, 200001, dtype=np.float32)
    exact = np.rint(srgb_encode(x) * 255)
    assert np.abs(linear_to_srgb_uint8(x).astype(int) - exact).max() <= 1
    assert np.mean(linear_to_srgb_uint8(x) == exact) > 0.999


def test_rec709_matrix():
    m = rgb_to_xyz((0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290))
    np.testing.assert_allclose(m[1], [0.2126, 0.7152, 0.0722], atol=1e-4)


def test_conversions_through_ocio_match_oiio():
    import OpenImageIO as oiio

    cfg = load_config(None)
    rng = np.random.default_rng(0)
    x = rng.random((4, 5, 3), dtype=np.float32)
    conv = conversion(cfg, LINEAR_REC709, "ACEScg")
    ref = oiio.ImageBufAlgo.colorconvert(oiio.ImageBuf(x), "lin_rec709", "ACEScg").get_pixels(oiio.FLOAT)
    np.testing.assert_allclose(conv(x), ref, atol=1e-6)
    grey = conv(x[:, :, :1])
    assert grey.shape == (4, 5, 1)


def test_same_space_is_no_conversion():
    cfg = load_config(None)
    assert conversion(cfg, "lin_rec709", LINEAR_REC709).kernel is None
    assert conversion(cfg, "srgb_tx", SRGB).kernel is None
    assert conversion(cfg, "Raw", LINEAR_REC709).kernel is None


def test_detection_by_metadata_and_convention(tmp_path):
    cfg = load_config(None)
    exr = read_props(str(write_file(tmp_path / "a.exr", np.zeros((2, 2, 3), np.float32), pixel_type="half")))
    png = read_props(str(write_file(tmp_path / "a.png", np.zeros((2, 2, 3), np.uint8))))
    tagged = read_props(
        str(write_file(tmp_path / "b.exr", np.zeros((2, 2, 3), np.float32), attrs=[("oiio:ColorSpace", "ACEScg")]))
    )
    assert detect_input_space(exr, cfg, None, "--t0-colorspace").name == LINEAR_REC709
    assert "convention" in detect_input_space(exr, cfg, None, "--t0-colorspace").reason
    assert detect_input_space(png, cfg, None, "--t0-colorspace").name == SRGB
    assert detect_input_space(tagged, cfg, None, "--t0-colorspace").name == "ACEScg"
    assert detect_input_space(png, cfg, "ACEScg", "--t0-colorspace").reason == "--t0-colorspace"


def test_exr_chromaticities_pick_a_linear_space(tmp_path):
    import OpenImageIO as oiio

    ap1 = (0.713, 0.293, 0.165, 0.830, 0.128, 0.044, 0.32168, 0.33767)
    path = write_file(
        tmp_path / "c.exr",
        np.zeros((2, 2, 3), np.float32),
        spec_edit=lambda s: s.attribute("chromaticities", oiio.TypeDesc("float[8]"), ap1),
    )
    choice = detect_input_space(read_props(str(path)), load_config(None), None, "--w-colorspace")
    assert choice.name == "ACEScg" and "chromaticities" in choice.reason


def test_unknown_colour_space_lists_valid_names():
    with pytest.raises(UsageError, match="Valid names:.*ACEScg"):
        load_config(None).resolve("ACEScgg", option="--t0-colorspace")


def test_working_space_follows_inputs_never_the_scene_linear_role():
    cfg = load_config(None)
    srgb = SpaceChoice(SRGB, "x")
    lin = SpaceChoice(LINEAR_REC709, "x")
    aces = SpaceChoice("ACEScg", "x")
    assert choose_working_space({"T0": srgb, "T1": srgb, "W": lin}, cfg, "linear", None).name == LINEAR_REC709
    assert choose_working_space({"T0": aces, "T1": aces, "W": aces}, cfg, "linear", None).name == "ACEScg"
    mixed = choose_working_space({"T0": aces, "T1": lin, "W": aces}, cfg, "linear", None)
    assert mixed.name == LINEAR_REC709 and "T1" in mixed.reason
    assert choose_working_space({"T0": lin, "T1": lin, "W": lin}, cfg, "display", None).name == SRGB
    assert choose_working_space({"T0": lin, "T1": lin, "W": lin}, cfg, "linear", "ACEScg").name == "ACEScg"


def test_missing_ocio_file_is_a_usage_error(tmp_path):
    with pytest.raises(UsageError, match="not found"):
        load_config(str(tmp_path / "nope.ocio"))


@pytest.mark.parametrize(
    "name", ["ITU-R BT.709", "P3-D65", "ITU-R BT.2020", "ACEScg", "ACES2065-1", "Adobe RGB (1998)"]
)
def test_rgb_to_xyz_matches_colour_science(name):
    """The normalised primary matrix (the filters' RGB -> XYZ for the working primaries) against
    colour-science's published matrices of the working spaces the built-in config offers."""
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message='"Matplotlib" related API')
        import colour

    space = colour.RGB_COLOURSPACES[name]
    chroma = (*space.primaries.reshape(-1), *space.whitepoint)
    # The published matrices are rounded (Adobe's to 5 decimals).
    np.testing.assert_allclose(rgb_to_xyz(chroma), space.matrix_RGB_to_XYZ, atol=1e-5)
