"""Reading every layout the inputs may come in, through the code paths a render uses."""

import numpy as np
import pytest

from bary_comp.errors import InputError
from bary_comp.io.channels import select_channels
from bary_comp.io.probe import read_props
from bary_comp.io.read import read_pixels
from bary_comp.io.write import FileFormat, write_image
from tests.imagefiles import read_file, write_file, write_raw_png


def load(path, layer=None):
    props = read_props(str(path))
    sel = select_channels(props, layer, label="T0")
    return read_pixels(str(path), sel, props.parts[sel.part]), sel


# Lossy compressions, read and written, are checked with a bound each in test_values_exr.py.
@pytest.mark.parametrize("compression", ["none", "zip", "piz", "rle"])
@pytest.mark.parametrize("pixel_type", ["half", "float"])
def test_exr_compressions_and_types(tmp_path, compression, pixel_type):
    data = np.random.default_rng(0).random((16, 20, 3), dtype=np.float32) * 4
    path = write_file(tmp_path / "a.exr", data, pixel_type=pixel_type, attrs=[("compression", compression)])
    px, _ = load(path)
    assert px.dtype == np.float32 and px.shape == (16, 20, 3)
    ref = data if pixel_type == "float" else data.astype(np.float16).astype(np.float32)
    assert np.abs(px - ref).max() == 0


def test_tiled_exr(tmp_path):
    data = np.random.default_rng(1).random((40, 50, 3), dtype=np.float32)

    def tiles(spec):
        spec.tile_width = 16
        spec.tile_height = 16

    px, _ = load(write_file(tmp_path / "t.exr", data, spec_edit=tiles))
    np.testing.assert_array_equal(px, data)


def test_uint_exr_channel_keeps_its_values(tmp_path):
    ids = np.arange(12, dtype=np.uint32).reshape(3, 4, 1) * 1000
    px, sel = load(write_file(tmp_path / "id.exr", ids, pixel_type="uint", channels=["Y"]))
    assert sel.integer_ids
    np.testing.assert_array_equal(px[:, :, 0], ids[:, :, 0].astype(np.float32))


def test_data_window_outside_is_zero(tmp_path):
    def window(spec):
        spec.x, spec.y = 2, 1
        spec.full_x, spec.full_y, spec.full_width, spec.full_height = 0, 0, 8, 6

    px, _ = load(write_file(tmp_path / "dw.exr", np.ones((3, 4, 3), np.float32), spec_edit=window))
    assert px.shape == (6, 8, 3)
    assert px[1:4, 2:6].min() == 1 and px.sum() == 3 * 4 * 3


def test_data_window_larger_than_display_is_cropped(tmp_path):
    def window(spec):
        spec.x, spec.y = -2, -2
        spec.full_x, spec.full_y, spec.full_width, spec.full_height = 0, 0, 4, 4

    data = np.arange(8 * 8 * 3, dtype=np.float32).reshape(8, 8, 3)
    px, _ = load(write_file(tmp_path / "big.exr", data, spec_edit=window))
    np.testing.assert_array_equal(px, data[2:6, 2:6])


def _multipart(path):
    import OpenImageIO as oiio

    s1 = oiio.ImageSpec(4, 3, 3, oiio.HALF)
    s1.attribute("name", "beauty")
    s2 = oiio.ImageSpec(4, 3, 4, oiio.FLOAT)
    s2.attribute("name", "diffuse")
    s2.channelnames = ("diffuse.R", "diffuse.G", "diffuse.B", "Z")
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), [s1, s2])
    out.write_image(np.full((3, 4, 3), 0.25, np.float32))
    out.open(str(path), s2, "AppendSubimage")
    layer = np.zeros((3, 4, 4), np.float32)
    layer[..., :3] = (0.1, 0.2, 0.3)
    layer[..., 3] = 9
    out.write_image(layer)
    out.close()
    return path


def test_multipart_default_is_first_part(tmp_path):
    px, _ = load(_multipart(tmp_path / "mp.exr"))
    np.testing.assert_allclose(px, 0.25)


def test_multipart_pick_by_part_or_layer_name(tmp_path):
    path = _multipart(tmp_path / "mp.exr")
    px, sel = load(path, "diffuse")
    assert sel.names == ("diffuse.R", "diffuse.G", "diffuse.B")
    np.testing.assert_allclose(px[0, 0], (0.1, 0.2, 0.3), atol=1e-6)


def test_unknown_layer_lists_the_layers(tmp_path):
    with pytest.raises(InputError, match="layers: beauty, diffuse"):
        load(_multipart(tmp_path / "mp.exr"), "specular")


def test_multilayer_single_part(tmp_path):
    data = np.zeros((2, 2, 6), np.float32)
    data[..., 3:] = 0.5
    path = write_file(tmp_path / "ml.exr", data, channels=["R", "G", "B", "spec.R", "spec.G", "spec.B"])
    px, _ = load(path, "spec")
    np.testing.assert_allclose(px, 0.5)
    px, _ = load(path)
    np.testing.assert_allclose(px, 0.0)


def test_deep_exr_is_refused(tmp_path):
    import OpenImageIO as oiio

    spec = oiio.ImageSpec(2, 2, 1, oiio.FLOAT)
    spec.channelnames = ("Z",)
    spec.deep = True
    deep = oiio.DeepData()
    deep.init(4, 1, (oiio.FLOAT,), ("Z",))
    path = str(tmp_path / "deep.exr")
    out = oiio.ImageOutput.create(path)
    assert out.open(path, spec)
    out.write_deep_image(deep)
    out.close()
    props = read_props(path)
    with pytest.raises(InputError, match="deep images are not supported"):
        select_channels(props, None, label="W")


def test_png_alpha_is_read_straight(tmp_path):
    data = np.zeros((2, 2, 4), np.uint8)
    data[..., :3] = 200
    data[..., 3] = 64
    px, sel = load(write_file(tmp_path / "a.png", data, attrs=[("oiio:UnassociatedAlpha", 1)]))
    assert sel.alpha == 3
    assert px.dtype == np.uint8 and px[0, 0, 0] == 200 and px[0, 0, 3] == 64


def test_png_16_bit(tmp_path):
    data = np.arange(12, dtype=np.uint16).reshape(2, 2, 3) * 5000
    px, _ = load(write_file(tmp_path / "a.png", data))
    assert px.dtype == np.uint16
    np.testing.assert_array_equal(px, data)


@pytest.mark.parametrize("bit_depth", [1, 2, 4, 8])
def test_png_grey_low_bit_depths(tmp_path, bit_depth):
    top = 2**bit_depth - 1
    rows = (np.arange(12).reshape(3, 4) % (top + 1)).astype(np.uint8)
    px, sel = load(write_raw_png(tmp_path / "g.png", rows, color_type=0, bit_depth=bit_depth))
    assert len(sel.colour) == 1
    np.testing.assert_allclose(px[:, :, 0].astype(float) / 255, rows / top, atol=1 / 255)


def test_png_palette_expands_to_rgb(tmp_path):
    palette = [(255, 0, 0), (0, 255, 0), (0, 0, 255)]
    rows = np.array([[0, 1, 2], [2, 1, 0]], np.uint8)
    px, sel = load(write_raw_png(tmp_path / "p.png", rows, color_type=3, bit_depth=8, palette=palette))
    assert len(sel.colour) == 3
    np.testing.assert_array_equal(px[0, 1], (0, 255, 0))


def test_grey_alpha_png(tmp_path):
    data = np.zeros((2, 2, 2), np.uint8)
    data[..., 0] = 100
    data[..., 1] = 255
    px, sel = load(write_file(tmp_path / "ga.png", data))
    assert len(sel.colour) == 1 and sel.alpha is not None


@pytest.mark.parametrize(
    "ext, dtype",
    [
        ("tif", np.uint8),
        ("tif", np.uint16),
        ("tif", np.float32),
        ("jpg", np.uint8),
        ("dpx", np.uint16),
        ("hdr", np.float32),
    ],
)
def test_other_formats_read(tmp_path, ext, dtype):
    data = (
        np.random.default_rng(2).random((8, 8, 3)) * (255 if dtype == np.uint8 else 65535 if dtype == np.uint16 else 2)
    ).astype(dtype)
    px, _ = load(write_file(tmp_path / f"a.{ext}", data))
    assert px.shape == (8, 8, 3)


def test_probe_reads_no_pixels_of_a_huge_header(tmp_path):
    import OpenImageIO as oiio

    path = str(tmp_path / "huge.exr")
    spec = oiio.ImageSpec(1, 1, 3, oiio.HALF)
    spec.full_width, spec.full_height = 100000, 100000
    out = oiio.ImageOutput.create(path)
    out.open(path, spec)
    out.write_image(np.zeros((1, 1, 3), np.float32))
    out.close()
    with pytest.raises(InputError, match="over the limit"):
        read_props(path)


def test_empty_and_garbage_files(tmp_path):
    (tmp_path / "empty.png").write_bytes(b"")
    with pytest.raises(InputError, match="empty"):
        read_props(str(tmp_path / "empty.png"))
    (tmp_path / "junk.exr").write_bytes(b"\x76\x2f\x31\x01" + b"\xff" * 64)
    with pytest.raises(InputError, match="junk.exr"):
        read_props(str(tmp_path / "junk.exr"))


def test_write_is_atomic_and_round_trips(tmp_path):
    data = np.random.default_rng(3).random((4, 5, 4), dtype=np.float32)
    path = str(tmp_path / "o.exr")
    write_image(
        path, data, FileFormat("float", (("compression", "zip"),)), ("R", "G", "B", "A"), (("bary-comp:version", "x"),)
    )
    np.testing.assert_array_equal(read_file(path), data)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.exr"]


def test_extension_that_lies_is_refused(tmp_path):
    png = write_file(tmp_path / "a.png", np.zeros((2, 2, 3), np.uint8))
    liar = tmp_path / "a.exr"
    liar.write_bytes(png.read_bytes())
    with pytest.raises(InputError, match="PNG data but its name says OPENEXR"):
        read_props(str(liar))


def test_one_pixel_image_is_fine(tmp_path):
    px, _ = load(write_file(tmp_path / "one.exr", np.ones((1, 1, 3), np.float32)))
    assert px.shape == (1, 1, 3)


def test_blender_multilayer_defaults_to_the_combined_layer(tmp_path):
    names = [
        "ViewLayer.Combined.A",
        "ViewLayer.Combined.B",
        "ViewLayer.Combined.G",
        "ViewLayer.Combined.R",
        "ViewLayer.Depth.Z",
        "ViewLayer.AO.B",
        "ViewLayer.AO.G",
        "ViewLayer.AO.R",
    ]
    data = np.zeros((2, 2, 8), np.float32)
    data[..., 3] = 0.75  # Combined.R
    data[..., 0] = 1.0  # Combined.A
    px, sel = load(write_file(tmp_path / "blender.exr", data, channels=names))
    assert sel.names[:3] == ("ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B")
    assert sel.alpha is not None
    np.testing.assert_allclose(px[0, 0, 0], 0.75)
