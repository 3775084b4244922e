"""Scene recipes: the [scene] table, [objects.NAME] tables and the composite's tables, read with
the line of every problem, written back to the same recipe."""

from __future__ import annotations

import textwrap

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bary_comp import filters
from bary_comp.errors import UsageError
from bary_comp.objects import ObjectSettings
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe import loads_recipe
from bary_comp.recipe.scene import (
    is_scene_recipe,
    load_scene_recipe,
    loads_scene_recipe,
    save_scene_recipe,
    scene_recipe_toml,
)
from bary_comp.recipe.scene_model import SceneOptions, SceneRecipe
from bary_comp.settings import PaintingSpace, Projection, SceneEngine, SceneLights


def read(text, folder="/shot"):
    return loads_scene_recipe(textwrap.dedent(text), "scene.toml", folder=folder)


def problems(text):
    with pytest.raises(UsageError) as info:
        read(text)
    assert info.value.exit_code == 2
    return [str(p) for p in info.value.problems]


def test_a_scene_recipe_as_data_paths_relative_to_its_folder():
    got = read(
        """
        version = 1
        [scene]
        scene = "lily.blend"
        t0_painting = "paint/shadow.png"
        t1_painting = "/abs/lit.exr"
        t1_painting_colorspace = "linear"
        passes = "passes"
        engine = "eevee"
        samples = 8
        w_samples = 64
        resolution = [1280, 720]
        projection = "sticky"
        projection_frame = 1
        lights = "separate"
        chain = "blur=sigma_px=3"
        [scene.light_paintings]
        "key light" = "key.png"
        [objects.water]
        reflection = 0.6
        ior = 1.33
        colour = [0.8, 0.9, 1]
        [objects."a:b"]
        fresnel = true
        [output]
        path = "lily.mp4"
        crf = 20
        """
    )
    assert got.scene == SceneOptions(
        scene="/shot/lily.blend",
        t0_painting="/shot/paint/shadow.png",
        t1_painting="/abs/lit.exr",
        t1_painting_colorspace=PaintingSpace.linear,
        light_paintings=(("key light", "/shot/key.png"),),
        passes="/shot/passes",
        engine=SceneEngine.eevee,
        samples=8,
        w_samples=64,
        resolution=(1280, 720),
        projection=Projection.sticky,
        projection_frame=1,
        lights=SceneLights.separate,
    )
    assert got.objects == {
        "water": ObjectSettings(reflection=0.6, ior=1.33, colour=(0.8, 0.9, 1.0)),
        "a:b": ObjectSettings(fresnel=True),
    }
    assert got.output == "/shot/lily.mp4" and got.options.crf == 20
    assert got.chain == filters.parse("blur=sigma_px=3")


def test_every_problem_with_its_line_at_once():
    assert problems(
        """
        version = 1
        [scene]
        samples = 0
        engine = "povray"
        resolution = [1280]
        colour = 3
        [objects.water]
        reflection = 2
        shape = "cube"
        [render]
        missing = "sometimes"
        """
    ) == [
        "scene.toml: line 3: scene.scene: missing: must be a string (a path)",
        "scene.toml: line 4: scene.samples: must be at least 1, got 0",
        "scene.toml: line 5: scene.engine: must be one of cycles, eevee, got a string 'povray'",
        "scene.toml: line 6: scene.resolution: must be [width, height] in pixels (1 to 65536 each), got [1280]",
        "scene.toml: line 7: scene.colour: unknown key; [scene] keys: "
        + ", ".join(
            [
                "scene",
                "t0_painting",
                "t1_painting",
                "t0_painting_colorspace",
                "t1_painting_colorspace",
                "passes",
                "cache",
                "engine",
                "samples",
                "t0_samples",
                "t1_samples",
                "w_samples",
                "seed",
                "animated_seed",
                "resolution",
                "camera",
                "pixel_filter_px",
                "threads",
                "projection",
                "projection_camera",
                "projection_frame",
                "lights",
                "caustics",
                "light_rig",
                "light_paintings",
                "chain",
            ]
        ),
        "scene.toml: line 9: objects.water.reflection: reflection must be in [0, 1], not 2",
        "scene.toml: line 10: objects.water.shape: shape must be one of inflate, flat, ground, not 'cube'",
        "scene.toml: line 12: render.missing: must be one of error, hold, black, got a string 'sometimes'",
    ]


def test_inputs_are_not_a_scene_recipes_and_a_plain_recipe_refuses_a_scene():
    assert problems('[scene]\nscene = "a.blend"\n[inputs]\nT0 = "x"\n') == [
        "scene.toml: line 3: inputs: unknown key; top-level (a scene recipe) keys: version, scene, objects, render, output"
    ]
    with pytest.raises(UsageError, match=r"this recipe names a scene \(\[scene\]\): bary-comp scene RECIPE renders it"):
        loads_recipe('[scene]\nscene = "a.blend"\n', "scene.toml")


def test_is_scene_recipe(tmp_path):
    (tmp_path / "a.toml").write_text('[scene]\nscene = "a.blend"\n')
    (tmp_path / "b.toml").write_text('[inputs]\nT0 = "x"\n')
    (tmp_path / "c.toml").write_text("[[[ not toml")
    assert [is_scene_recipe(tmp_path / n) for n in ("a.toml", "b.toml", "c.toml", "nope.toml")] == [
        True,
        False,
        False,
        False,
    ]


names = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), min_size=1, max_size=6)
settings_ = st.builds(
    ObjectSettings,
    reflection=st.none() | st.floats(0, 1),
    ior=st.none() | st.floats(0.1, 3),
    fresnel=st.none() | st.booleans(),
    colour=st.none() | st.tuples(*[st.floats(0, 4)] * 3),
)


@settings(max_examples=60)
@given(
    objects=st.dictionaries(names, settings_, max_size=3),
    samples=st.integers(1, 4096),
    w_samples=st.none() | st.integers(1, 4096),
    lights=st.sampled_from(list(SceneLights)),
    resolution=st.none() | st.tuples(st.integers(1, 8192), st.integers(1, 8192)),
    light=names,
)
def test_written_and_read_back_the_same(tmp_path_factory, objects, samples, w_samples, lights, resolution, light):
    folder = tmp_path_factory.mktemp("r")
    recipe = SceneRecipe(
        SceneOptions(
            scene=str(folder / "s.blend"),
            t0_painting=str(folder / "t0.png"),
            t1_painting="/elsewhere/t1.png",
            light_paintings=((light, str(folder / "k.png")),),
            samples=samples,
            w_samples=w_samples,
            lights=lights,
            resolution=resolution,
        ),
        objects,
        RenderOptions(chain=filters.parse("blur=sigma_px=2.5"), fps=25.0),
        str(folder / "out.mp4"),
    )
    save_scene_recipe(recipe, folder / "scene.toml")
    text = (folder / "scene.toml").read_text()
    assert 'scene = "s.blend"' in text and 't1_painting = "/elsewhere/t1.png"' in text
    assert load_scene_recipe(folder / "scene.toml") == recipe
    assert scene_recipe_toml(recipe).startswith("# bary-comp recipe: bary-comp scene THIS_FILE renders it")
