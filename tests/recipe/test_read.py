"""Reading recipes: the three forms as data, paths relative to the recipe's folder, and every
kind of problem reported with the file, the line and the key, all at once."""

import os
import textwrap

import numpy as np
import pytest

from bary_comp import filters
from bary_comp.errors import UsageError
from bary_comp.pipeline.inputs import Light, Ramp, light_inputs, ramp_inputs, three_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe import Recipe, load_recipe, loads_recipe
from bary_comp.settings import BlendSpace, ExrType, Missing, RampBasis
from tests.exrfiles import write_exr


def recipe(text, folder="/shot"):
    return loads_recipe(textwrap.dedent(text), "shot.toml", folder=folder)


def problems(text):
    with pytest.raises(UsageError) as info:
        recipe(text)
    assert info.value.exit_code == 2
    return [str(p) for p in info.value.problems]


def test_three_inputs_with_settings_and_output():
    got = recipe(
        """
        version = 1
        [inputs]
        T0 = "T0"
        T1 = "/abs/T1"
        W = "w/w.####.exr"
        w_layer = "diffuse"
        t1_colorspace = "ACEScg"
        chain = "hue=shift_deg=30,blur=sigma_px=2"
        [render]
        frames = "1001-1010"
        missing = "hold"
        blend_space = "display"
        clamp_w = false
        [output]
        path = "comp/c.####.exr"
        exr_type = "float"
        fps = 25
        """
    )
    opts = RenderOptions(
        frames="1001-1010",
        missing="hold",
        blend_space="display",
        clamp_w=False,
        w_layer="diffuse",
        t1_colorspace="ACEScg",
        chain=filters.parse("hue=shift_deg=30,blur=sigma_px=2"),
        exr_type="float",
        fps=25.0,
    )
    assert got == Recipe(three_inputs("/shot/T0", "/abs/T1", "/shot/w/w.####.exr", opts), opts, "/shot/comp/c.####.exr")
    # Choices come back as the enums, numbers with the option's type.
    assert got.options.missing is Missing.hold and got.options.blend_space is BlendSpace.display
    assert got.options.exr_type is ExrType.float and isinstance(got.options.fps, float)


def test_lights_as_data():
    got = recipe(
        """
        [inputs]
        T0 = "T0"
        t0_layer = "beauty"
        [[inputs.light]]
        name = "key"
        painting = "T1_key"
        weight = "W_key"
        chain = "hue=shift_deg=20"
        weight_layer = "Combined_key"
        [[inputs.light]]
        name = "rim"
        painting = "T1_rim"
        weight = "W_rim"
        painting_colorspace = "sRGB"
        [render]
        weights = "clamp"
        """
    )
    opts = RenderOptions(t0_layer="beauty", weights="clamp")
    lights = [
        Light("key", "/shot/T1_key", "/shot/W_key", filters.parse("hue=shift_deg=20"), weight_layer="Combined_key"),
        Light("rim", "/shot/T1_rim", "/shot/W_rim", painting_colorspace="sRGB"),
    ]
    assert got == Recipe(light_inputs("/shot/T0", lights, opts), opts, None)


def test_ramp_as_data_with_default_knots():
    got = recipe(
        """
        [inputs]
        paintings = ["shadow", "mid", "lit"]
        W = "W"
        basis = "bernstein"
        """
    )
    ramp = Ramp((0.0, 0.5, 1.0), RampBasis.bernstein)
    opts = RenderOptions()
    assert got == Recipe(ramp_inputs(["/shot/shadow", "/shot/mid", "/shot/lit"], "/shot/W", ramp, opts), opts, None)
    knots = recipe('[inputs]\npaintings = ["a", "b", "c"]\nW = "W"\nknots = [0, 0.4, 1]\n').inputs.ramp
    assert knots == Ramp((0.0, 0.4, 1.0))


def test_chain_as_tables_as_in_a_chain_file():
    got = recipe(
        """
        [inputs]
        T0 = "a"
        T1 = "b"
        W = "c"
        [[inputs.chain]]
        name = "hue"
        shift_deg = 12.5
        [[inputs.chain]]
        name = "soft"
        """
    )
    assert got.options.chain == filters.parse("hue=shift_deg=12.5") + filters.PRESETS["soft"]
    assert got.inputs.weights[0].chain == got.options.chain


def test_paths_are_relative_to_the_recipe_file(tmp_path):
    (tmp_path / "shot").mkdir()
    path = tmp_path / "shot" / "s.toml"
    path.write_text('[inputs]\nT0 = "T0"\nT1 = "../T1"\nW = "$HOME/~W"\n[render]\nocio = "cfg.ocio"\n')
    got = load_recipe(path)
    assert [s.path for s in got.inputs] == [
        str(tmp_path / "shot" / "T0"),
        str(tmp_path / "T1"),
        str(tmp_path / "shot" / "$HOME" / "~W"),
    ]
    assert got.options.ocio == str(tmp_path / "shot" / "cfg.ocio")


def test_a_filter_file_is_relative_to_the_recipe_file():
    got = recipe('[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\nchain = "paper=texture=tex.png"\n')
    assert got.options.chain[0].texture == "/shot/tex.png"


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # An unknown key, with the keys there are.
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\nt2 = "d"\n',
            "line 5: inputs.t2: unknown key; [inputs] (T0, T1, W) keys: T0, T1, W,",
        ),
        (
            'color = 1\n[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n',
            "line 1: color: unknown key; top-level keys: version, inputs, render, output",
        ),
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n[render]\nframe = "1"\n',
            "line 6: render.frame: unknown key; [render] keys: frames, missing,",
        ),
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n[output]\npth = "x"\n',
            "line 6: output.pth: unknown key; [output] keys: path, display,",
        ),
        # A wrong type.
        ('[inputs]\nT0 = "a"\nT1 = "b"\nW = 3\n', "line 4: inputs.W: must be a string (a path), got an integer 3"),
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n[render]\nclamp_w = "yes"\n',
            "line 6: render.clamp_w: must be true or false, got a string 'yes'",
        ),
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n[output]\ncrf = 1.5\n',
            "line 6: output.crf: must be an integer, got a number 1.5",
        ),
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n[output]\nfps = true\n',
            "line 6: output.fps: must be a number, got a boolean True",
        ),
        ('[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\nrender = 3\n', "line 5: inputs.render: unknown key"),
        (
            'render = 3\n[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n',
            "line 1: render: must be a table ([render]), got an integer",
        ),
        # A bad choice, with the choices.
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n[render]\nmissing = "skip"\n',
            "line 6: render.missing: must be one of error, hold, black, got a string 'skip'",
        ),
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n\n[output]\n\ncodec = "av1"\n',
            "line 8: output.codec: must be one of h264, h265, prores, prores4444, vp9, ffv1",
        ),
        (
            '[inputs]\npaintings = ["a", "b"]\nW = "c"\nbasis = "cubic"\n',
            "line 4: inputs.basis: must be one of linear, bernstein",
        ),
        # Out of range, bad frames, bad chains.
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n[output]\npng_compression = 12\n',
            "line 6: output.png_compression: must be 0 to 9, got 12",
        ),
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n[render]\nframes = "1-x"\n',
            "line 6: render.frames: cannot parse '1-x' as a frame set",
        ),
        ('[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\nchain = "hue=shift=3"\n', "line 5: inputs.chain: "),
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n[[inputs.chain]]\nname = "hue"\n[[inputs.chain]]\nname = "nope"\n',
            "line 7: inputs.chain#2: unknown filter 'nope'",
        ),
        # A missing key or table.
        ('[inputs]\nT0 = "a"\nW = "c"\n', "line 1: inputs.T1: missing: must be a string (a path)"),
        ("version = 1\n", "inputs: missing: a recipe needs a [inputs] table"),
        (
            '[inputs]\nT0 = "a"\n[[inputs.light]]\nname = "key"\npainting = "p"\n',
            "line 3: inputs.light#1.weight: missing",
        ),
        # The version, the forms' own rules.
        ('version = 2\n[inputs]\nT0 = "a"\nT1 = "b"\nW = "c"\n', "line 1: version: 2 is not supported; valid: 1"),
        (
            '[inputs]\nT0 = "a"\nT1 = "b"\n[[inputs.light]]\nname = "k"\npainting = "p"\nweight = "w"\n',
            "line 3: inputs.T1: unknown key; [inputs] with [[inputs.light]] keys: T0,",
        ),
        (
            '[inputs]\nT0 = "a"\n[[inputs.light]]\nname = "k"\npainting = "p"\nweight = "w"\n[[inputs.light]]\nname = "k"\npainting = "p"\nweight = "w"\n',
            "line 8: inputs.light#2.name: 'k': each light needs a name of its own",
        ),
        ('[inputs]\npaintings = ["a"]\nW = "c"\n', "line 2: inputs.paintings: must be an array of two or more paths"),
        (
            '[inputs]\npaintings = ["a", "b", "c"]\nW = "c"\nknots = [0, 1]\n',
            "line 4: inputs.knots: must be an array of 3 numbers (one per painting)",
        ),
        (
            '[inputs]\npaintings = ["a", "b", "c"]\nW = "c"\nknots = [0, 0.7, 0.5]\n',
            "line 4: inputs.knots: must increase from each painting to the next",
        ),
    ],
)
def test_each_problem_names_the_file_the_line_and_the_key(text, expected):
    found = problems(text)
    assert len(found) == 1, found
    assert found[0].startswith("shot.toml: " + expected), found[0]


def test_every_problem_is_listed_at_once():
    with pytest.raises(UsageError) as info:
        recipe('[output]\ncrf = -1\n[inputs]\nT0 = 1\nT1 = "b"\nW = "c"\nx = 2\n[render]\nmissing = "skip"\n')
    message = str(info.value)
    assert message.startswith("shot.toml: 4 problems in the recipe:")
    parts = ("line 2: output.crf", "line 4: inputs.T0", "line 7: inputs.x", "line 9: render.missing")
    assert [message.index(p) for p in parts] == sorted(message.index(p) for p in parts)  # in line order


def test_bad_toml_names_the_line_and_column():
    with pytest.raises(UsageError) as info:
        recipe('[inputs]\nT0 = "a"\nT1 = \n')
    assert str(info.value).startswith("shot.toml: not a valid TOML recipe: ")
    assert "line 3, column" in str(info.value)


def test_unreadable_and_non_utf8_files(tmp_path):
    with pytest.raises(UsageError, match="cannot read the recipe"):
        load_recipe(tmp_path / "none.toml")
    (tmp_path / "latin.toml").write_bytes(b'[inputs]\nT0 = "\xe9"\n')
    with pytest.raises(UsageError, match="not UTF-8"):
        load_recipe(tmp_path / "latin.toml")


def test_a_byte_order_mark_and_crlf_line_ends(tmp_path):
    (tmp_path / "s.toml").write_bytes(
        b'\xef\xbb\xbf[inputs]\r\nT0 = "a"\r\nT1 = "b"\r\nW = "c"\r\n[render]\r\nmissing = 1\r\n'
    )
    with pytest.raises(UsageError, match=r"s.toml: line 6: render.missing: must be one of"):
        load_recipe(tmp_path / "s.toml")


def test_nothing_is_expanded_or_run(tmp_path, monkeypatch):
    monkeypatch.setenv("SHOT", "/elsewhere")
    got = recipe('[inputs]\nT0 = "${SHOT}/T0"\nT1 = "~/T1"\nW = "$(touch x)"\n', folder=tmp_path)
    assert [s.path for s in got.inputs] == [os.path.join(tmp_path, p) for p in ("${SHOT}/T0", "~/T1", "$(touch x)")]
    assert not (tmp_path / "x").exists()


def light_group_shot(tmp_path, names=("key", "rim")):
    """A multilayer W with a Blender light group per name, and a painting folder per light."""
    channels = [f"ViewLayer.Combined{s}.{c}" for s in ("", *(f"_{n}" for n in names)) for c in "RGB"]
    pixels = np.random.default_rng(3).random((4, 6, len(channels)), dtype=np.float32)
    write_exr(tmp_path / "W" / "w.1001.exr", pixels, channels=channels)
    for name in names:
        (tmp_path / f"T1_{name}").mkdir()


def test_a_light_group_expands_to_its_lights(tmp_path):
    light_group_shot(tmp_path)
    got = recipe(
        """
        [inputs]
        T0 = "T0"
        [[inputs.light]]
        name = "fill"
        painting = "T1_fill"
        weight = "W_fill"
        [inputs.light_group]
        weight = "W/w.####.exr"
        layers = "Combined_*"
        paintings = "T1_{light}"
        chains = { rim = "blur=sigma_px=2" }
        """,
        folder=tmp_path,
    )
    w = str(tmp_path / "W" / "w.####.exr")
    lights = [
        Light("fill", str(tmp_path / "T1_fill"), str(tmp_path / "W_fill")),
        Light("key", str(tmp_path / "T1_key"), w, weight_layer="ViewLayer.Combined_key"),
        Light(
            "rim", str(tmp_path / "T1_rim"), w, filters.parse("blur=sigma_px=2"), weight_layer="ViewLayer.Combined_rim"
        ),
    ]
    opts = RenderOptions()
    assert got == Recipe(light_inputs(str(tmp_path / "T0"), lights, opts), opts, None)


@pytest.mark.parametrize(
    ("group", "expected"),
    [
        ('layers = "Diffuse_*"\npaintings = "T1_{light}"', "line 3: inputs.light_group: "),
        ('layers = "Combined_*"\npaintings = "P_{light}"', "light groups without a painting"),
        ('layers = "Combined_*"\npaintings = "T1_{light}"\nchains = { back = "blur" }', "a W chain for 'back'"),
        ('layers = "Combined_*"', "line 3: inputs.light_group.paintings: missing"),
        ('layers = "Combined_*"\npaintings = "T1_{light}"\nglob = 1', "line 7: inputs.light_group.glob: unknown key"),
    ],
)
def test_light_group_problems_name_the_line(tmp_path, group, expected):
    light_group_shot(tmp_path)
    text = f'[inputs]\nT0 = "T0"\n[inputs.light_group]\nweight = "W/w.####.exr"\n{group}\n'
    with pytest.raises(UsageError) as info:
        loads_recipe(text, "shot.toml", folder=tmp_path)
    assert expected in str(info.value), str(info.value)
    assert str(info.value).startswith("shot.toml: line ")


def test_a_light_group_and_a_light_of_the_same_name(tmp_path):
    light_group_shot(tmp_path)
    text = '[inputs]\nT0 = "T0"\n[[inputs.light]]\nname = "key"\npainting = "a"\nweight = "b"\n'
    text += '[inputs.light_group]\nweight = "W/w.1001.exr"\nlayers = "Combined_*"\npaintings = "T1_{light}"\n'
    with pytest.raises(UsageError, match="line 7: inputs.light_group: gives a light 'key', named in"):
        loads_recipe(text, "shot.toml", folder=tmp_path)
