"""The command line's inputs as an ``Inputs``, parsed and mapped without rendering: the three
forms, each light's own settings and the defaults every light shares, and each wrong command
line a usage error that says what to give."""

from types import SimpleNamespace

import numpy as np
import pytest
import typer

from bary_comp.cli.app import RENDER, render_app
from bary_comp.cli.inputs import inputs_from_args
from bary_comp.cli.options import TWO_WORDS, build_chain, join_light_words, render_options
from bary_comp.errors import BaryCompError, UsageError
from bary_comp.pipeline.inputs import InputSpec, Ramp, Role, three_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.settings import RampBasis
from tests.imagefiles import write_file


def parse(*argv):
    """(args, options) of ``bary-comp ARGV -o o.mp4`` as the render command gets them."""
    command = typer.main.get_command(render_app)
    with command.make_context("bary-comp", [*argv, "-o", "o.mp4"]) as ctx:
        args = SimpleNamespace(**ctx.params)
    return args, render_options(RENDER, args, chain=build_chain(args.w_filter, args.chain, args.preset))


def inputs_of(*argv):
    return inputs_from_args(*parse(*argv))


def test_three_paths_are_today_s_inputs():
    args, options = parse("t0/", "t1/", "w/", "--t1-layer", "diffuse", "--w-colorspace", "Raw", "-w", "blur=sigma_px=3")
    inputs = inputs_from_args(args, options)
    assert inputs == three_inputs("t0/", "t1/", "w/", options)
    assert inputs.paintings[0].layer == "diffuse" and inputs.weights[0].colorspace == "Raw"
    assert str(inputs.weights[0].chain) == "blur=sigma_px=3.0"


def test_lights_in_both_spellings_named_by_position_or_name():
    inputs = inputs_of("t0/", "--light", "a/", "b/", "--light", "key=c/,d/", "--light", "rim=e/", "f/")
    assert inputs.base == InputSpec("T0", "t0/", Role.base)
    assert [(s.label, s.path, s.light) for s in inputs.paintings] == [
        ("T1:1", "a/", "1"),
        ("T1:key", "c/", "key"),
        ("T1:rim", "e/", "rim"),
    ]
    assert [(s.label, s.path) for s in inputs.weights] == [("W:1", "b/"), ("W:key", "d/"), ("W:rim", "f/")]
    assert inputs.ramp is None


def test_a_light_s_own_chain_replaces_the_shared_one():
    inputs = inputs_of(
        "t0/",
        "--light",
        "key=a/,b/",
        "--light",
        "rim=c/,d/",
        "--light-filter",
        "key=hue=shift_deg=20",
        "--light-filter",
        "key=blur=sigma_px=2",
        "-w",
        "saturation=factor=2",
    )
    key, rim = inputs.weights
    assert key.chain == "hue=shift_deg=20,blur=sigma_px=2"
    assert str(rim.chain) == "saturation=factor=2.0"


def test_layers_and_colour_spaces_per_light_else_for_every_light():
    inputs = inputs_of(
        "t0/",
        "--light",
        "key=a.exr,b.exr",
        "--light",
        "rim=c.exr,d.exr",
        "--w-layer",
        "diffuse",
        "--t1-colorspace",
        "sRGB",
        "--light-layer",
        "key:weight=spec",
        "--light-layer",
        "rim:painting=beauty",
        "--light-colorspace",
        "key:painting=ACEScg",
        "--t0-layer",
        "base",
    )
    assert inputs.base.layer == "base"
    (key_p, rim_p), (key_w, rim_w) = inputs.paintings, inputs.weights
    assert (key_p.layer, key_p.colorspace, key_w.layer) == (None, "ACEScg", "spec")
    assert (rim_p.layer, rim_p.colorspace, rim_w.layer) == ("beauty", "sRGB", "diffuse")
    assert key_p.colorspace_option == "--light-colorspace key:painting=NAME"


def test_ramp_knots_evenly_spaced_or_given():
    inputs = inputs_of("--ramp", "p0/", "p1/", "p2/", "w/", "--w-layer", "diffuse")
    assert [s.label for s in inputs] == ["P0", "P1", "P2", "W"]
    assert [s.path for s in inputs] == ["p0/", "p1/", "p2/", "w/"]
    assert inputs.ramp == Ramp((0.0, 0.5, 1.0), RampBasis.linear) and inputs.weights[0].layer == "diffuse"
    inputs = inputs_of("p0/", "p1/", "w/", "--ramp", "--knots", "0.25,0.75", "--basis", "bernstein")
    assert inputs.ramp == Ramp((0.25, 0.75), RampBasis.bernstein)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["t0/", "t1/"], "2 input(s) given: give T0 T1 W; or T0 with --light"),
        (["a", "b", "c", "d"], "4 input(s) given"),
        (["t0/", "t1/", "--light", "a", "b"], "--light takes T0 alone"),
        (["t0/", "--light", "a/"], "--light a/: give --light T1 W"),
        (["t0/", "--light", "a/", "-w", "blur"], "--light a/: give"),
        (["--ramp", "p0/", "w/"], "--ramp takes two or more paintings and W, got 2"),
        (["--ramp", "p0/", "p1/", "w/", "--light", "a", "b"], "--light does not apply to a ramp"),
        (["--ramp", "p0/", "p1/", "w/", "--t1-layer", "x"], "--t1-layer does not apply to a ramp"),
        (["--ramp", "p0/", "p1/", "w/", "--knots", "0,x"], "--knots: give numbers"),
        (["t0/", "t1/", "w/", "--knots", "0,1"], "--knots does not apply to inputs without --ramp"),
        (["t0/", "t1/", "w/", "--basis", "bernstein"], "--basis does not apply"),
        (["t0/", "t1/", "w/", "--light-filter", "1=blur"], "--light-filter does not apply to T0 T1 W"),
        (["t0/", "--light", "a", "b", "--light-filter", "key=blur"], "no light named 'key' (the lights: 1)"),
        (["t0/", "--light", "a", "b", "--light-filter", "blur"], "--light-filter blur: give NAME=CHAIN"),
        (["t0/", "--light", "a", "b", "--light-layer", "1=x"], "--light-layer 1=x: give NAME:painting=VALUE"),
        (["t0/", "--light", "a", "b", "--light-colorspace", "1:alpha=x"], "--light-colorspace 1:alpha=x"),
        (["t0/", "w.exr", "--paintings", "T1_{light}/"], "--paintings names the lit paintings of --w-layers"),
        (["t0/", "--w-layers", "Combined_*", "--paintings", "x"], "--w-layers takes T0 and the multilayer W, got 1"),
        (["t0/", "w.exr", "--w-layers", "Combined_*"], "--w-layers: give --paintings TEMPLATE"),
    ],
)
def test_wrong_command_lines_say_which_forms_exist(argv, message):
    with pytest.raises(UsageError) as error:
        inputs_of(*argv)
    assert message in str(error.value)
    assert error.value.exit_code == 2


def test_two_word_lights_are_joined_before_parsing():
    assert join_light_words(["t0", "--light", "a", "b", "-o", "x"]) == ["t0", "--light", f"a{TWO_WORDS}b", "-o", "x"]
    # The one-word form takes no second word; a flag or the end is not a weight; -- ends options.
    assert join_light_words(["--light", "k=a,b", "t0"]) == ["--light", "k=a,b", "t0"]
    assert join_light_words(["--light", "a", "-w", "blur"]) == ["--light", "a", "-w", "blur"]
    assert join_light_words(["t0", "--light", "a"]) == ["t0", "--light", "a"]
    assert join_light_words(["--", "--light", "a", "b"]) == ["--", "--light", "a", "b"]


def test_options_without_lights_keep_their_meaning():
    options = RenderOptions(t1_layer="x")
    args, _ = parse("t0/", "t1/", "w/")
    assert inputs_from_args(args, options).paintings[0].layer == "x"


def light_group_files(root):
    """A multilayer W (a Blender view layer with the light groups key and rim) and T1_key/, T1_rim/."""
    rng = np.random.default_rng(2)
    names = [f"ViewLayer.Combined_{g}.{c}" for g in ("key", "rim") for c in "RGB"]
    write_file(root / "w.exr", rng.random((4, 5, 6)).astype(np.float32), channels=names)
    for group in ("key", "rim"):
        write_file(root / f"T1_{group}" / "x.0001.exr", rng.random((4, 5, 3)).astype(np.float32))
    return root / "w.exr"


def test_light_groups_give_a_light_per_layer_with_the_settings_by_name(tmp_path):
    w = light_group_files(tmp_path)
    template = str(tmp_path / "T1_{light}")
    inputs = inputs_of(
        "t0/",
        str(w),
        "--w-layers",
        "Combined_*",
        "--paintings",
        template,
        "--light-filter",
        "rim=invert",
        "--t1-colorspace",
        "ACEScg",
        "--light",
        "fill=f1/,f2/",
    )
    assert [(s.label, s.path, s.layer) for s in inputs.weights] == [
        ("W:key", str(w), "ViewLayer.Combined_key"),
        ("W:rim", str(w), "ViewLayer.Combined_rim"),
        ("W:fill", "f2/", None),
    ]
    assert [s.path for s in inputs.paintings] == [str(tmp_path / "T1_key"), str(tmp_path / "T1_rim"), "f1/"]
    assert {s.colorspace for s in inputs.paintings} == {"ACEScg"}
    assert inputs.weights[1].chain == "invert" and inputs.weights[0].chain == inputs.weights[2].chain


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--w-layers", "Diffuse_*"], "no layer matches 'Diffuse_*'"),
        (["--w-layers", "Combined_*", "--w-layer", "x"], "--w-layer and --w-layers"),
    ],
)
def test_light_group_errors(tmp_path, extra, message):
    w = light_group_files(tmp_path)
    with pytest.raises(BaryCompError) as error:
        inputs_of("t0/", str(w), "--paintings", str(tmp_path / "T1_{light}"), *extra)
    assert message in str(error.value) and error.value.exit_code == 2


def test_a_light_group_without_its_painting_names_it(tmp_path):
    w = light_group_files(tmp_path)
    with pytest.raises(BaryCompError) as error:
        inputs_of("t0/", str(w), "--w-layers", "Combined_*", "--paintings", str(tmp_path / "P_{light}"))
    assert "without a painting" in str(error.value) and "P_key" in str(error.value)
