"""The output plan on its own: what each output kind is written as, decided before any pixel."""

import pytest

from bary_comp.colour.config import LINEAR_REC709, SRGB
from bary_comp.errors import UsageError
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan


def _out(seqs, name, **options):
    tmp, _ = seqs
    return make_plan(
        str(tmp / "T0"), str(tmp / "T1"), str(tmp / "W"), str(tmp / "out" / name), RenderOptions(**options)
    ).output


def test_exr_is_scene_linear_half_zip_by_default(seqs):
    out = _out(seqs, "c.####.exr")
    assert out.linear and not out.is_video and out.bit_depth == 32
    assert out.file_format.pixel_type == "half" and ("compression", "zip") in out.file_format.attributes
    assert out.space == LINEAR_REC709 and ("oiio:ColorSpace", LINEAR_REC709) in out.metadata
    assert [out.path(f) for f in (1001, 1004)] == [str(seqs[0] / "out" / f"c.{f}.exr") for f in (1001, 1004)]
    wide = _out(seqs, "c.####.exr", exr_type="float", exr_compression="piz")
    assert wide.file_format.pixel_type == "float" and ("compression", "piz") in wide.file_format.attributes


def test_png_is_display_encoded_8_bit_unless_asked(seqs):
    out = _out(seqs, "c.####.png")
    assert not out.linear and out.space == SRGB and out.bit_depth == 8 and out.fast_srgb8
    assert out.file_format.pixel_type == "uint8" and ("png:sRGB", 1) in out.file_format.attributes
    deep = _out(seqs, "c.####.png", bit_depth=16)
    assert deep.file_format.pixel_type == "uint16" and not deep.fast_srgb8


def test_video_takes_its_container_default_codec_and_the_inputs_rate(seqs):
    out = _out(seqs, "c.mp4")
    assert out.is_video and out.pattern is None and out.codec.name == "h264" and out.fps == 24.0
    assert out.path(1003) == str(seqs[0] / "out" / "c.mp4")
    assert _out(seqs, "c.mov").codec.name == "prores"
    assert _out(seqs, "c.mkv", bit_depth=16).codec.pix_fmt == "gbrp16le"


@pytest.mark.parametrize(
    "name, options, words",
    [
        ("c.####.jpg", {"bit_depth": 16}, "--bit-depth 16 is not available for .jpg"),
        ("c.####.exr", {"bit_depth": 16}, "--bit-depth does not apply to .exr"),
        ("c.####.exr", {"exr_compression": "lzma"}, "--exr-compression: unknown 'lzma'"),
        ("c.####.png", {"png_compression": 10}, "--png-compression must be 0-9"),
        ("c.mp4", {"codec": "prores"}, "--codec prores cannot go in a .mp4 file"),
        ("c.mp4", {"crf": 64}, "--crf must be 0-63"),
        ("c.gif", {}, "-o: unsupported output type .gif"),
        ("c.####.png", {"display": "sRGB - Display"}, "--display and --view go together"),
    ],
)
def test_bad_output_settings_are_usage_errors(seqs, name, options, words):
    with pytest.raises(UsageError) as err:
        _out(seqs, name, **options)
    assert words in str(err.value) and err.value.exit_code == 2


def test_a_setting_for_another_format_is_not_checked(seqs):
    """--jpeg-quality only matters for JPEG: a PNG render with a bad one starts."""
    assert _out(seqs, "c.####.png", jpeg_quality=0).extension == ".png"
