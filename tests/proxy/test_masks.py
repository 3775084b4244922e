"""The mask sources: a folder's channel rule and its errors, a label image's colours (anti-aliased
edges to the nearer colour) and its errors."""

import os

import numpy as np
import pytest

from bary_comp.errors import InputError
from bary_comp.io.png import encode_png
from bary_comp.proxy import ProxyOptions, build_proxy
from bary_comp.proxy.masks import label_masks, mask_of_pixels, read_label_image, read_mask_folder
from tests.proxy.helpers import disc, rect, write_mask

H, W = 40, 60


def _png(path, codes):
    with open(path, "wb") as handle:
        handle.write(encode_png(np.ascontiguousarray(codes, np.uint8), srgb=True))
    return str(path)


def test_alpha_is_the_mask_unless_the_image_is_opaque():
    rgba = np.zeros((4, 4, 4), np.float32)
    rgba[..., 3] = [[0, 1, 1, 0]] * 4
    assert np.array_equal(mask_of_pixels(rgba), rgba[..., 3])
    rgba[..., 3] = 1
    rgba[..., 0] = rgba[..., 1] = rgba[..., 2] = [[0, 0, 1, 1]] * 4
    assert np.array_equal(mask_of_pixels(rgba), rgba[..., 0])
    grey = np.full((2, 2, 1), 0.75, np.float32)
    assert np.all(mask_of_pixels(grey) == 0.75)


def test_a_folder_names_objects_by_stem_and_reads_codes_as_data(tmp_path):
    folder = tmp_path / "m"
    folder.mkdir()
    codes = np.zeros((H, W, 4), np.uint8)
    codes[10:20, 10:30] = [255, 255, 255, 128]  # code 128 is 0.502: inside
    _png(folder / "cloud.png", codes)
    write_mask(str(folder / "hill.png"), rect(H, W, 0, 25, W, H))
    (folder / "notes.txt").write_text("not a mask")
    masks = read_mask_folder(str(folder))
    assert masks.names == ("cloud", "hill") and not masks.ordered
    assert (masks.masks[0] > 0.5).sum() == 200


@pytest.mark.parametrize(
    "make, message",
    [
        (
            lambda d: (
                write_mask(f"{d}/a.png", disc(H, W, 20, 20, 5)),
                write_mask(f"{d}/b.png", disc(H + 1, W, 20, 20, 5)),
            ),
            "masks of different sizes: 'b' is 60x41, 'a'",
        ),
        (
            lambda d: write_mask(f"{d}/a.png", np.full((H, W), 0.49, np.float32)),
            "mask 'a' is empty: no pixel is above 0.5",
        ),
        (
            lambda d: (
                write_mask(f"{d}/a.png", disc(H, W, 20, 20, 5)),
                write_mask(f"{d}/a.tif", disc(H, W, 20, 20, 5)),
            ),
            "two masks name the object 'a'",
        ),
        (lambda d: None, "the folder holds no mask images"),
    ],
)
def test_bad_folders_are_named_errors(tmp_path, make, message):
    folder = tmp_path / "m"
    folder.mkdir()
    make(str(folder))
    with pytest.raises(InputError, match=message):
        build_proxy(str(folder))


COLOURS = {"sky": (135, 206, 235), "boat": (192, 64, 32), "pond": (40, 90, 160)}


def _labels(tmp_path, image, extra=""):
    toml = tmp_path / "labels.toml"
    lines = ["[colours]"] + [f"{n} = [{r}, {g}, {b}]" for n, (r, g, b) in COLOURS.items()]
    toml.write_text(extra + "\n".join(lines) + '\n[objects.pond]\nshape = "ground"\n')
    return _png(tmp_path / "labels.png", image), str(toml)


def _label_image():
    image = np.zeros((H, W, 3), np.uint8)
    image[:] = COLOURS["sky"]
    image[25:] = COLOURS["pond"]
    image[12:27, 20:40] = COLOURS["boat"]
    # An anti-aliased edge: a 30/70 mix of boat and sky, and one of boat and pond.
    image[11, 20:40] = np.round(0.3 * np.array(COLOURS["boat"]) + 0.7 * np.array(COLOURS["sky"]))
    image[27, 20:40] = np.round(0.6 * np.array(COLOURS["boat"]) + 0.4 * np.array(COLOURS["pond"]))
    return image


def test_a_label_image_gives_one_object_per_colour_edges_to_the_nearer(tmp_path):
    path, toml = _labels(tmp_path, _label_image())
    masks = read_label_image(path, toml)
    assert masks.names == ("sky", "boat", "pond") and masks.ordered
    by = dict(zip(masks.names, masks.masks))
    assert by["sky"][11, 30] == 1 and by["boat"][27, 30] == 1  # each mix went to its nearer colour
    assert np.array_equal(sum(by.values()), np.ones((H, W)))
    assert masks.settings["pond"].shape == "ground"
    proxy = build_proxy(path, ProxyOptions(labels=toml, tilt_deg=30))
    assert proxy.object("pond").depth_m is None


def test_a_label_colour_without_a_name_is_an_error(tmp_path):
    image = _label_image()
    image[2:4, 2:4] = (250, 250, 0)
    path, toml = _labels(tmp_path, image)
    with pytest.raises(InputError, match=r"have no name, e.g. #fafa00 \(4 pixels, the first at x=2, y=2\)"):
        read_label_image(path, toml)


def test_label_mixes_follow_the_line_between_two_colours():
    colours = np.array([[0.0, 0, 0], [1.0, 1, 1], [1.0, 0, 0]])
    pixels = np.array([[[0.2, 0.2, 0.2], [0.9, 0.9, 0.9], [0.5, 0.0, 0.0], [0.0, 0.0, 1.0]]])
    labels, unnamed = label_masks(pixels, colours, 0.05)
    assert labels.tolist() == [[0, 1, 0, -1]] and unnamed.tolist() == [[0.0, 0.0, 1.0]]


def test_label_toml_errors(tmp_path):
    path, toml = _labels(tmp_path, _label_image(), extra="tolerance = 2\n")
    with pytest.raises(InputError, match=r"tolerance must be a number in \[0, 1\)"):
        read_label_image(path, toml)
    os.remove(toml)
    with pytest.raises(InputError, match="cannot read the labels"):
        read_label_image(path, toml)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_mask_holding_nan_or_inf_is_an_error(tmp_path, bad):
    import OpenImageIO as oiio

    folder = tmp_path / "m"
    folder.mkdir()
    values = disc(H, W, 20, 20, 8)[:, :, None].copy()
    values[3, 4] = bad
    out = oiio.ImageOutput.create(str(folder / "a.exr"))
    out.open(str(folder / "a.exr"), oiio.ImageSpec(W, H, 1, oiio.FLOAT))
    out.write_image(values)
    out.close()
    with pytest.raises(InputError, match="mask 'a' holds NaN or infinite values"):
        build_proxy(str(folder))
