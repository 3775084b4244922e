"""Writing recipes: ``loads_recipe(recipe_toml(r)) == r`` for every form and every setting
(hypothesis), paths inside the recipe's folder written relative to it, and the text itself."""

import os
import tomllib
from dataclasses import fields, replace

from hypothesis import given, settings
from hypothesis import strategies as st

from bary_comp import filters
from bary_comp.pipeline.inputs import Light, Ramp, light_inputs, ramp_inputs, three_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe import Recipe, load_recipe, loads_recipe, recipe_toml, save_recipe
from bary_comp.recipe.model import INPUT_FIELDS, SETTINGS
from bary_comp.recipe.write import toml_string
from bary_comp.settings import Missing, RampBasis

text = st.text(st.characters(blacklist_categories=("Cs",)), min_size=1, max_size=12)
segment = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="/\0"), min_size=1, max_size=8)
segment = segment.filter(lambda s: s not in (".", ".."))
# Absolute paths, half of them inside the folder the recipe is written for.
path = st.tuples(st.sampled_from(["/shot", "/elsewhere"]), st.lists(segment, min_size=1, max_size=3)).map(
    lambda p: "/".join([p[0], *p[1]])
)
chain = st.one_of(
    st.none(),
    st.floats(-360, 360, allow_nan=False).map(lambda d: filters.parse(f"hue=shift_deg={d!r}")),
    st.sampled_from(["blur=sigma_px=2.5,saturation=factor=1.6", "pointillist", "temporal=radius_frames=2"]).map(
        filters.parse
    ),
)


def _setting(s):
    if isinstance(s.kind, type):
        found = st.sampled_from(list(s.kind))
    elif s.kind == "int":
        found = st.integers(int(s.low) if s.low is not None else -(2**40), int(s.high) if s.high is not None else 2**40)
    elif s.kind == "float":
        found = st.floats(s.low, s.high, allow_nan=False, allow_infinity=False)
    elif s.kind == "bool":
        found = st.booleans()
    elif s.kind == "str":
        found = text
    elif s.kind == "path":
        found = path
    else:
        found = st.sampled_from(["1001-1048", "1-100x2", "1,5,9"]) | st.lists(st.integers(-9999, 9999), min_size=1).map(
            tuple
        )
    return st.none() | found if s.optional else found


settings_values = st.fixed_dictionaries({s.name: _setting(s) for s in SETTINGS})
layer = st.none() | text


@st.composite
def recipes(draw):
    opts = RenderOptions(**draw(settings_values))
    form = draw(st.sampled_from(["three", "lights", "ramp"]))
    if form == "three":
        own = {k: draw(layer) for k in INPUT_FIELDS[:-1]}
        opts = replace(opts, **own, chain=draw(chain))
        inputs = three_inputs(draw(path), draw(path), draw(path), opts)
    elif form == "lights":
        opts = replace(opts, t0_layer=draw(layer), t0_colorspace=draw(layer))
        names = draw(st.lists(text, min_size=1, max_size=3, unique=True))
        lights = [
            Light(n, draw(path), draw(path), draw(chain), draw(layer), draw(layer), draw(layer), draw(layer))
            for n in names
        ]
        inputs = light_inputs(draw(path), lights, opts)
    else:
        opts = replace(opts, w_layer=draw(layer), w_colorspace=draw(layer), chain=draw(chain))
        count = draw(st.integers(2, 4))
        knots = sorted(draw(st.sets(st.floats(-2, 2, allow_nan=False), min_size=count, max_size=count)))
        ramp = Ramp(tuple(knots), draw(st.sampled_from(list(RampBasis))))
        inputs = ramp_inputs([draw(path) for _ in range(count)], draw(path), ramp, opts)
    return Recipe(inputs, opts, draw(st.none() | path))


@settings(max_examples=300)
@given(recipes())
def test_round_trip(recipe):
    assert loads_recipe(recipe_toml(recipe)) == recipe
    # Written for /shot: the paths there are relative, and come back the same read from /shot.
    written = recipe_toml(recipe, folder="/shot")
    assert '"/shot/' not in written
    assert loads_recipe(written, folder="/shot") == recipe


def test_every_render_option_has_a_place_in_a_recipe():
    placed = {s.name for s in SETTINGS} | set(INPUT_FIELDS)
    assert placed == {f.name for f in fields(RenderOptions)}


def test_save_and_load_a_file(tmp_path):
    opts = RenderOptions(missing="black", chain=filters.parse("blur=sigma_px=3"))
    recipe = Recipe(
        three_inputs(str(tmp_path / "T0"), "/abs/T1", str(tmp_path / "sub" / "W"), opts), opts, str(tmp_path / "o.mp4")
    )
    save_recipe(recipe, tmp_path / "shot.toml")
    data = tomllib.loads((tmp_path / "shot.toml").read_text())
    assert data["inputs"] == {"T0": "T0", "T1": "/abs/T1", "W": os.path.join("sub", "W"), "chain": "blur=sigma_px=3.0"}
    assert data["output"] == {"path": "o.mp4"} and data["render"] == {"missing": "black"}
    assert load_recipe(tmp_path / "shot.toml") == recipe
    # Moved with its inputs, the recipe follows them.
    os.rename(tmp_path, tmp_path.with_name("moved"))
    moved = load_recipe(tmp_path.with_name("moved") / "shot.toml")
    assert (
        moved.inputs.base.path == str(tmp_path.with_name("moved") / "T0")
        and moved.inputs.paintings[0].path == "/abs/T1"
    )


def test_defaults_are_not_written():
    opts = RenderOptions()
    written = recipe_toml(Recipe(three_inputs("/a", "/b", "/c", opts), opts))
    assert tomllib.loads(written) == {"version": 1, "inputs": {"T0": "/a", "T1": "/b", "W": "/c"}}
    assert written.startswith("# bary-comp recipe")


def test_an_empty_chain_is_no_chain():
    opts = RenderOptions(chain=filters.Chain())
    written = recipe_toml(Recipe(three_inputs("/a", "/b", "/c", opts), opts))
    assert "chain" not in tomllib.loads(written)["inputs"]


def test_strings_with_quotes_controls_and_non_ascii():
    for value in ['a "b" \\ c', "tab\there\nnew", "\x00\x1f\x7f", "é字😀"]:
        assert tomllib.loads(f"k = {toml_string(value)}")["k"] == value


def test_one_text_for_equal_values_of_other_types():
    """fps=24 from the API and 24.0 from the command line, knots (0, 1) and (0.0, 1.0): the
    recorded recipe, hence the output's bytes, must not depend on which."""

    def text(fps, knots):
        opts = RenderOptions(fps=fps, missing="hold")
        return recipe_toml(Recipe(ramp_inputs(["/a", "/b"], "/w", Ramp(knots), opts), opts))

    assert text(24, (0, 1)) == text(24.0, (0.0, 1.0))
    opts = RenderOptions(missing="hold")
    assert recipe_toml(Recipe(three_inputs("/a", "/b", "/c", opts), opts)) == recipe_toml(
        Recipe(three_inputs("/a", "/b", "/c", replace(opts, missing=Missing.hold)), replace(opts, missing=Missing.hold))
    )
