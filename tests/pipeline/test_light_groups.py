"""Lights from the light groups of one weight render: Blender multilayer EXRs (the one Blender
rendered, in tests/data, and ones written with OpenImageIO), Arnold-style ``<aov>_<group>``
layers and multi-part files with one part per group."""

import numpy as np
import pytest

from bary_comp.errors import InputError, UsageError
from bary_comp.io.channels import select_channels
from bary_comp.io.probe import read_props
from bary_comp.pipeline.inputs import Light, light_inputs
from bary_comp.pipeline.light_groups import light_group_lights
from bary_comp.pipeline.options import RenderOptions
from tests.exrfiles import DATA, write_exr, write_parts

BLENDER = DATA / "blender" / "multilayer.exr"  # tests/data/blender/make_multilayer.py, Blender 3.4
SIZE = (6, 8)


def rgb(*layers, extra=()):
    """Channel names: R, G, B of each layer (a prefix), then ``extra``."""
    return [f"{layer}.{c}" for layer in layers for c in "RGB"] + list(extra)


def one_part(path, channels):
    pixels = np.random.default_rng(len(channels)).random((*SIZE, len(channels)), dtype=np.float32)
    return write_exr(path, pixels, channels=channels)


def paintings(tmp_path, *names):
    """Folders T1_<name>/ (their contents do not matter here) and the template naming them."""
    for name in names:
        (tmp_path / f"T1_{name}").mkdir()
    return str(tmp_path / "T1_{light}")


def test_blender_light_group_of_the_committed_render(tmp_path):
    template = paintings(tmp_path, "key")
    (light,) = light_group_lights(str(BLENDER), "Combined_*", template)
    assert light == Light("key", str(tmp_path / "T1_key"), str(BLENDER), weight_layer="ViewLayer.Combined_key")
    # The full name matches too, and the layer is one the reader selects.
    assert light_group_lights(str(BLENDER), "ViewLayer.Combined_*", template) == [light]
    selection = select_channels(read_props(str(BLENDER)), light.weight_layer, label="W:key")
    assert selection.names == tuple(f"ViewLayer.Combined_key.{c}" for c in "RGB")


def test_blender_layout_with_two_groups_in_file_order(tmp_path):
    w = one_part(
        tmp_path / "W" / "w.1001.exr",
        rgb("ViewLayer.Combined", "ViewLayer.Combined_rim", "ViewLayer.Combined_key", extra=["ViewLayer.Depth.Z"]),
    )
    lights = light_group_lights(str(w), "Combined_*", paintings(tmp_path, "key", "rim"))
    # An EXR part stores its channels sorted by name, whatever order they were written in.
    assert [(x.name, x.weight_layer) for x in lights] == [
        ("key", "ViewLayer.Combined_key"),
        ("rim", "ViewLayer.Combined_rim"),
    ]
    assert [x.painting for x in lights] == [str(tmp_path / "T1_key"), str(tmp_path / "T1_rim")]
    inputs = light_inputs(str(tmp_path / "T0"), lights, RenderOptions())
    assert [s.label for s in inputs] == ["T0", "T1:key", "T1:rim", "W:key", "W:rim"]
    assert [s.layer for s in inputs.weights] == ["ViewLayer.Combined_key", "ViewLayer.Combined_rim"]


def test_arnold_style_aov_and_group_names(tmp_path):
    w = one_part(tmp_path / "w.exr", ["R", "G", "B", "A", *rgb("RGBA_key", "RGBA_fill"), "Z"])
    lights = light_group_lights(str(w), "RGBA_*", paintings(tmp_path, "key", "fill"))
    assert [(x.name, x.weight_layer, x.weight) for x in lights] == [
        ("fill", "RGBA_fill", str(w)),
        ("key", "RGBA_key", str(w)),
    ]


def test_multipart_file_with_one_part_per_group(tmp_path):
    rng = np.random.default_rng(3)
    w = write_parts(
        tmp_path / "w.exr",
        [(name, rng.random((*SIZE, 3), dtype=np.float32), ["R", "G", "B"]) for name in ("beauty", "lg_key", "lg_rim")],
    )
    template = paintings(tmp_path, "key", "rim", "beauty", "lg_key", "lg_rim")
    lights = light_group_lights(str(w), "lg_*", template)
    assert [(x.name, x.weight_layer) for x in lights] == [("key", "lg_key"), ("rim", "lg_rim")]
    props = read_props(str(w))
    assert [select_channels(props, x.weight_layer, label="W").part for x in lights] == [1, 2]
    # '*' alone matches every part, the beauty too; parts keep the order they were written in.
    assert [x.name for x in light_group_lights(str(w), "*", template)] == ["beauty", "lg_key", "lg_rim"]


def test_a_sequence_is_read_from_its_first_frame(tmp_path):
    one_part(tmp_path / "W" / "w.1002.exr", rgb("ViewLayer.Combined_key"))
    one_part(tmp_path / "W" / "w.1001.exr", rgb("ViewLayer.Combined_key", "ViewLayer.Combined_rim"))
    template = paintings(tmp_path, "key", "rim")
    for w in (tmp_path / "W", tmp_path / "W" / "w.####.exr"):
        lights = light_group_lights(str(w), "Combined_*", template)
        assert [x.name for x in lights] == ["key", "rim"] and {x.weight for x in lights} == {str(w)}


def test_paintings_as_sequence_patterns(tmp_path):
    w = one_part(tmp_path / "w.exr", rgb("RGBA_key"))
    one_part(tmp_path / "T1_key" / "p.1001.exr", ["R", "G", "B"])
    (light,) = light_group_lights(str(w), "RGBA_*", str(tmp_path / "T1_{light}" / "p.####.exr"))
    assert light.painting == str(tmp_path / "T1_key" / "p.####.exr")


def test_glob_wildcards_and_the_beauty_layer(tmp_path):
    w = one_part(tmp_path / "w.exr", rgb("ViewLayer.Combined", "ViewLayer.Combined_k1", "ViewLayer.Combined_k22"))
    template = paintings(tmp_path, "_k1", "_k22", "1", "22", "k2")
    # 'Combined*' would name the beauty '' - it is no light.
    assert [x.name for x in light_group_lights(str(w), "Combined*", template)] == ["_k1", "_k22"]
    assert [x.name for x in light_group_lights(str(w), "Combined_?*", template)] == ["1", "22"]
    assert [x.name for x in light_group_lights(str(w), "Combined_[!x]*", template)] == ["1", "22"]
    assert [x.name for x in light_group_lights(str(w), "Combined_*2", template)] == ["k2"]


def test_chains_go_to_their_lights(tmp_path):
    w = one_part(tmp_path / "w.exr", rgb("RGBA_key", "RGBA_rim"))
    lights = light_group_lights(str(w), "RGBA_*", paintings(tmp_path, "key", "rim"), chains={"rim": "gamma=2"})
    assert [x.chain for x in lights] == [None, "gamma=2"]
    with pytest.raises(InputError, match="a W chain for 'fill', but no layer gives that light; .*: key, rim") as bad:
        light_group_lights(str(w), "RGBA_*", paintings(tmp_path, "x"), chains={"fill": "gamma=2"})
    assert bad.value.path == str(w) and bad.value.exit_code == 2


def test_nothing_matching_names_the_file_and_its_layers(tmp_path):
    with pytest.raises(InputError) as bad:
        light_group_lights(str(BLENDER), "Lightgroup_*", paintings(tmp_path, "key"))
    assert bad.value.path == str(BLENDER) and bad.value.exit_code == 2
    assert bad.value.message == (
        "W: no layer matches 'Lightgroup_*'; layers: ViewLayer.Combined, ViewLayer.Combined_key, "
        "ViewLayer.Depth, ViewLayer.DiffCol, ViewLayer.Normal"
    )
    plain = one_part(tmp_path / "plain.exr", ["R", "G", "B"])
    with pytest.raises(InputError, match="no layer matches 'RGBA_\\*'; layers: none"):
        light_group_lights(str(plain), "RGBA_*", paintings(tmp_path, "a"))


def test_missing_paintings_are_all_listed(tmp_path):
    w = one_part(tmp_path / "w.exr", rgb("RGBA_key", "RGBA_rim", "RGBA_fill"))
    template = paintings(tmp_path, "rim")
    with pytest.raises(InputError) as bad:
        light_group_lights(str(w), "RGBA_*", template)
    assert bad.value.path == str(w) and bad.value.exit_code == 2
    assert bad.value.message == (
        "W: light groups without a painting (no such path): "
        f"fill (layer RGBA_fill): {tmp_path / 'T1_fill'}; key (layer RGBA_key): {tmp_path / 'T1_key'}"
    )
    # A pattern with no frame on disk is no painting either.
    with pytest.raises(InputError, match="rim \\(layer RGBA_rim\\): .*T1_rim/p.####.exr"):
        light_group_lights(str(w), "RGBA_*", str(tmp_path / "T1_{light}" / "p.####.exr"))


def test_two_view_layers_giving_one_light_are_refused(tmp_path):
    w = one_part(tmp_path / "w.exr", rgb("Day.Combined_key", "Night.Combined_key"))
    template = paintings(tmp_path, "key")
    with pytest.raises(InputError, match="'Day.Combined_key' and 'Night.Combined_key' both give the light 'key'"):
        light_group_lights(str(w), "Combined_*", template)
    (light,) = light_group_lights(str(w), "Night.Combined_*", template)
    assert light.weight_layer == "Night.Combined_key"


@pytest.mark.parametrize("glob", ["Combined_key", "*_*"])
def test_a_glob_needs_one_star(tmp_path, glob):
    with pytest.raises(UsageError, match="needs exactly one '\\*'"):
        light_group_lights(str(BLENDER), glob, paintings(tmp_path, "key"))


@pytest.mark.parametrize(
    "template, message", [("T1/", "has no {light}"), ("T1_{name}/", "not valid"), ("T1_{light/", "not valid")]
)
def test_a_template_must_name_the_light(tmp_path, template, message):
    with pytest.raises(UsageError, match=message):
        light_group_lights(str(BLENDER), "Combined_*", str(tmp_path / template))


def test_w_that_is_missing_or_a_video(tmp_path):
    with pytest.raises(InputError, match="W: no such file"):
        light_group_lights(str(tmp_path / "nope.exr"), "Combined_*", paintings(tmp_path, "key"))
    video = tmp_path / "w.mp4"
    video.write_bytes(b"\0" * 16)
    with pytest.raises(InputError, match="a video has none"):
        light_group_lights(str(video), "Combined_*", str(tmp_path / "T1_{light}"))
