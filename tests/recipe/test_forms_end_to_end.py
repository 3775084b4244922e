"""Recipes of several lights, of a ramp and of a light group, end to end: a recipe renders the
bytes of the same render through the Python API, its output records it, and the recorded
recipe (read with OpenImageIO directly, then through ``recorded_recipe_of``) renders the same
pixels again."""

import os
import tomllib

import numpy as np
import OpenImageIO as oiio

from bary_comp import Light, render
from bary_comp.recipe import load_recipe
from bary_comp.recipe.embedded import recorded_recipe_of
from tests.exrfiles import write_exr
from tests.imagefiles import read_file, write_sequence

FRAMES = range(1001, 1004)


def sequences(root, *labels):
    rng = np.random.default_rng(5)
    for label in labels:
        write_sequence(root / label, "x", {f: rng.integers(0, 256, (10, 12, 3)).astype(np.uint8) for f in FRAMES})


def render_recipe(recipe, output):
    """The recipe through the Python API: its inputs and every setting."""
    return render(output=output, inputs=recipe.inputs, **vars(recipe.options))


def recorded_text(path):
    image = oiio.ImageInput.open(str(path))
    text = image.spec().getattribute("bary-comp:recipe")
    image.close()
    return text


def same_bytes(a, b):
    names = sorted(os.listdir(a))
    return names == sorted(os.listdir(b)) and all((a / n).read_bytes() == (b / n).read_bytes() for n in names)


def rendered_again(root, first, again):
    """Render the recipe ``first`` records into ``again``; whether its pixels are ``first``'s."""
    recipe = recorded_recipe_of(str(root / first / "c.####.exr"))
    assert recipe.output == str(root / first / "c.####.exr")
    render_recipe(recipe, str(root / again / "c.####.exr"))
    names = sorted(os.listdir(root / first))
    return all(np.array_equal(read_file(root / again / n), read_file(root / first / n)) for n in names)


def test_several_lights(tmp_path):
    sequences(tmp_path, "T0", "T1_key", "W_key", "T1_rim", "W_rim")
    (tmp_path / "lights.toml").write_text(
        '[inputs]\nT0 = "T0"\n'
        '[[inputs.light]]\nname = "key"\npainting = "T1_key"\nweight = "W_key"\nchain = "hue=shift_deg=25"\n'
        '[[inputs.light]]\nname = "rim"\npainting = "T1_rim"\nweight = "W_rim"\n'
        '[render]\nweights = "clamp"\n[output]\npath = "a/c.####.exr"\nexr_type = "float"\n'
    )
    recipe = load_recipe(tmp_path / "lights.toml")
    render_recipe(recipe, recipe.output)
    lights = [
        Light("key", str(tmp_path / "T1_key"), str(tmp_path / "W_key"), chain="hue=shift_deg=25"),
        Light("rim", str(tmp_path / "T1_rim"), str(tmp_path / "W_rim")),
    ]
    render(
        output=str(tmp_path / "api" / "c.####.exr"),
        base=str(tmp_path / "T0"),
        lights=lights,
        weights="clamp",
        exr_type="float",
    )
    assert same_bytes(tmp_path / "a", tmp_path / "api")

    data = tomllib.loads(recorded_text(tmp_path / "a" / "c.1002.exr"))
    assert data["inputs"]["T0"] == str(tmp_path / "T0")
    assert [(x["name"], x["painting"], x["weight"], x.get("chain")) for x in data["inputs"]["light"]] == [
        ("key", str(tmp_path / "T1_key"), str(tmp_path / "W_key"), "hue=shift_deg=25.0"),
        ("rim", str(tmp_path / "T1_rim"), str(tmp_path / "W_rim"), None),
    ]
    assert data["render"] == {"weights": "clamp"} and data["output"] == {"exr_type": "float"}
    assert rendered_again(tmp_path, "a", "b")


def test_a_ramp(tmp_path):
    sequences(tmp_path, "shadow", "mid", "lit", "W")
    (tmp_path / "ramp.toml").write_text(
        '[inputs]\npaintings = ["shadow", "mid", "lit"]\nW = "W"\nknots = [0, 0.3, 1]\nbasis = "bernstein"\n'
        'chain = "blur=sigma_px=1"\n[output]\npath = "a/c.####.exr"\n'
    )
    recipe = load_recipe(tmp_path / "ramp.toml")
    render_recipe(recipe, recipe.output)
    paintings = [str(tmp_path / p) for p in ("shadow", "mid", "lit")]
    render(
        output=str(tmp_path / "api" / "c.####.exr"),
        ramp=paintings,
        w=str(tmp_path / "W"),
        knots=(0, 0.3, 1),
        basis="bernstein",
        chain="blur=sigma_px=1",
    )
    assert same_bytes(tmp_path / "a", tmp_path / "api")
    data = tomllib.loads(recorded_text(tmp_path / "a" / "c.1001.exr"))
    assert data["inputs"] == {
        "paintings": paintings,
        "knots": [0.0, 0.3, 1.0],
        "basis": "bernstein",
        "W": str(tmp_path / "W"),
        "chain": "blur=sigma_px=1.0",
    }
    assert rendered_again(tmp_path, "a", "b")


def test_a_light_group(tmp_path):
    sequences(tmp_path, "T0", "T1_key", "T1_rim")
    rng = np.random.default_rng(8)
    channels = [f"ViewLayer.Combined{s}.{c}" for s in ("", "_key", "_rim") for c in "RGB"]
    for f in FRAMES:
        write_exr(
            tmp_path / "W" / f"w.{f}.exr",
            rng.random((10, 12, 9), dtype=np.float32),
            channels=channels,
            pixel_type="float",
        )
    (tmp_path / "group.toml").write_text(
        '[inputs]\nT0 = "T0"\n[inputs.light_group]\nweight = "W/w.####.exr"\nlayers = "Combined_*"\n'
        'paintings = "T1_{light}"\nchains = { rim = "saturation=factor=0.5" }\n[output]\npath = "a/c.####.exr"\n'
    )
    recipe = load_recipe(tmp_path / "group.toml")
    render_recipe(recipe, recipe.output)
    data = tomllib.loads(recorded_text(tmp_path / "a" / "c.1003.exr"))
    w = str(tmp_path / "W" / "w.####.exr")
    # The recorded recipe names the lights the group gave, one by one.
    assert data["inputs"]["light"] == [
        {"name": "key", "painting": str(tmp_path / "T1_key"), "weight": w, "weight_layer": "ViewLayer.Combined_key"},
        {
            "name": "rim",
            "painting": str(tmp_path / "T1_rim"),
            "weight": w,
            "chain": "saturation=factor=0.5",
            "weight_layer": "ViewLayer.Combined_rim",
        },
    ]
    assert rendered_again(tmp_path, "a", "b")
