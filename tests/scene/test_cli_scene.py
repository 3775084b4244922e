"""``bary-comp scene`` end to end around a stand-in Blender (tests/scene/fakeblender.py): the passes
folder and shot.toml, the composite against numpy, the cache (a look change renders nothing, a
light change renders only W), --resume, and every error path with its exit code."""

from __future__ import annotations

import json
import os
import tomllib

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import RENDER
from bary_comp.cli.scene import scene_app
from tests.imagefiles import read_file

pytestmark = pytest.mark.usefixtures("private_cache")

APP = scene_app(RENDER)
T0, T1 = 0.2, 0.8  # the stand-in's flat passes


def run(*args):
    result = CliRunner().invoke(APP, ["scene", *map(str, args)])
    assert "Traceback" not in (result.output or ""), result.output
    return result


@pytest.fixture
def shot(tmp_path, fake_blender, fake_scene, paintings):
    """``scene(**fields)`` and the command line's start for it."""

    def args(scene_path, *more):
        t0, t1 = paintings
        return (scene_path, "--t0-painting", t0, "--t1-painting", t1, "--blender-python", fake_blender.path, *more)

    return args


def test_the_passes_folder_its_recipe_and_the_composite(tmp_path, shot, fake_scene, fake_blender):
    scene = fake_scene(w={"1": 0.25, "2": 0.5, "3": 1.0})
    out = tmp_path / "comp" / "c.####.exr"
    r = run(*shot(scene, "--passes", tmp_path / "passes", "-o", out, "-q"))
    assert r.exit_code == 0, r.output
    for name in ("T0", "T1", "W"):
        assert sorted(os.listdir(tmp_path / "passes" / name)) == [f"{name}.{f:04d}.exr" for f in (1, 2, 3)]
    for frame, w in ((1, 0.25), (2, 0.5), (3, 1.0)):
        got = read_file(tmp_path / "comp" / f"c.{frame:04d}.exr")
        np.testing.assert_allclose(got, T1 * w + T0 * (1 - w), atol=2e-3)  # half floats
    recipe = tomllib.loads((tmp_path / "passes" / "shot.toml").read_text())
    assert recipe["inputs"] == {"T0": "T0/T0.####.exr", "T1": "T1/T1.####.exr", "W": "W/W.####.exr"}
    assert recipe["output"]["fps"] == 24.0 and "frames" not in recipe.get("render", {})
    # the proxies stand still: T0 and T1 rendered once and linked to every frame; W follows the sun
    assert sorted(fake_blender.rendered()) == [("T0", 1), ("T1", 1), ("W", 1), ("W", 2), ("W", 3)]
    assert os.path.samefile(tmp_path / "passes" / "T0" / "T0.0001.exr", tmp_path / "passes" / "T0" / "T0.0003.exr")


def test_shot_toml_renders_with_the_render_command(tmp_path, shot, fake_scene):
    from bary_comp.cli.app import main

    assert run(*shot(fake_scene(w=0.75), "--passes", tmp_path / "p", "-q", "-w", "blur=sigma_px=0")).exit_code == 0
    with pytest.raises(SystemExit) as exit_:
        main(["render", str(tmp_path / "p" / "shot.toml"), "-o", str(tmp_path / "o.####.exr"), "-q"])
    assert exit_.value.code in (0, None)
    np.testing.assert_allclose(read_file(tmp_path / "o.0002.exr"), T1 * 0.75 + T0 * 0.25, atol=2e-3)
    assert "chain" in tomllib.loads((tmp_path / "p" / "shot.toml").read_text())["inputs"]


def test_a_look_change_renders_nothing_and_a_light_change_only_w(tmp_path, shot, fake_scene, fake_blender):
    scene = fake_scene(lighting="sun-a")
    assert run(*shot(scene, "-o", tmp_path / "a.####.exr", "-q")).exit_code == 0
    assert len(fake_blender.rendered()) == 3  # a still scene: each pass rendered once, linked to every frame
    fake_blender.clear()
    r = run(*shot(scene, "-o", tmp_path / "b.####.exr", "-q", "-w", "saturation=factor=0.5", "--clamp-w"))
    assert r.exit_code == 0, r.output
    assert fake_blender.rendered() == []
    fake_scene(lighting={"1": "sun-a", "2": "sun-b", "3": "sun-c"})  # the same file, its sun moved
    assert run(*shot(scene, "-o", tmp_path / "c.####.exr", "-q")).exit_code == 0
    assert sorted(fake_blender.rendered()) == [("W", 2), ("W", 3)]  # frame 1's sun is where it was


def test_samples_per_pass_reach_blender(tmp_path, shot, fake_scene, fake_blender):
    scene = fake_scene(geometry={"1": "a", "2": "b", "3": "c"})
    assert run(*shot(scene, "--passes", tmp_path / "p", "-q", "--samples", "4", "--w-samples", "64")).exit_code == 0
    assert {(e["pass"], e["samples"]) for e in fake_blender.entries()} == {("T0", 4), ("T1", 4), ("W", 64)}


def test_separate_lights_sum_to_w_and_shot_toml_is_the_several_lights_form(tmp_path, shot, fake_scene, paintings):
    scene = fake_scene(
        lights=[{"name": "key light", "type": "SUN"}, {"name": "rim", "type": "AREA"}], world_emits=True, w=0.9
    )
    out = tmp_path / "c.####.exr"
    r = run(*shot(scene, "--passes", tmp_path / "p", "--lights", "separate", "--light-painting", f"rim={paintings[1]}"))
    assert r.exit_code == 0, r.output
    parts = [read_file(tmp_path / "p" / n / f"{n}.0001.exr") for n in ("W_key_light", "W_rim", "W_world")]
    np.testing.assert_allclose(sum(parts), read_file(tmp_path / "p" / "W" / "W.0001.exr"), atol=2e-3)
    assert sorted(os.listdir(tmp_path / "p")) == [
        ".bary-comp",
        "T0",
        "T1",
        "T1_rim",
        "W",
        "W_key_light",
        "W_rim",
        "W_world",
        "shot.toml",
    ]
    recipe = tomllib.loads((tmp_path / "p" / "shot.toml").read_text())
    assert [(x["name"], x["painting"], x["weight"]) for x in recipe["inputs"]["light"]] == [
        ("key_light", "T1/T1.####.exr", "W_key_light/W_key_light.####.exr"),
        ("rim", "T1_rim/T1_rim.####.exr", "W_rim/W_rim.####.exr"),
        ("world", "T1/T1.####.exr", "W_world/W_world.####.exr"),
    ]
    from bary_comp.cli.app import main

    with pytest.raises(SystemExit):
        main(["render", str(tmp_path / "p" / "shot.toml"), "-o", str(out), "-q"])
    w = 0.9 / 3
    expected = T0 + w * (T1 - T0) + w * (0.9 - T0) + w * (T1 - T0)  # the rim light has its own T1 (0.9)
    np.testing.assert_allclose(read_file(tmp_path / "c.0001.exr"), expected, atol=3e-3)


def test_resume_keeps_what_is_there_and_foreign_frames_need_an_option(tmp_path, shot, fake_scene, fake_blender):
    scene = fake_scene(geometry={"1": "a", "2": "b", "3": "c"})
    passes = tmp_path / "p"
    assert run(*shot(scene, "--passes", passes, "-q", "--frames", "1-2")).exit_code == 0
    fake_blender.clear()
    assert run(*shot(scene, "--passes", passes, "-q", "--resume")).exit_code == 0
    assert sorted(fake_blender.rendered()) == [("T0", 3), ("T1", 3), ("W", 3)]
    (passes / "W" / "W.0004.exr").write_bytes(b"someone else's")
    fake_scene(frame_end=4, geometry={"1": "a", "2": "b", "3": "c", "4": "d"})
    r = run(*shot(scene, "--passes", passes, "-q"))
    assert r.exit_code == 2 and "did not write" in r.output and "W.0004.exr" in r.output and "--overwrite" in r.output
    assert (passes / "W" / "W.0004.exr").read_bytes() == b"someone else's"  # never replaced unasked
    assert run(*shot(scene, "--passes", passes, "-q", "--resume")).exit_code == 0
    assert (passes / "W" / "W.0004.exr").read_bytes() == b"someone else's"
    assert run(*shot(scene, "--passes", passes, "-q", "--overwrite")).exit_code == 0
    assert (passes / "W" / "W.0004.exr").read_bytes()[:4] == b"\x76\x2f\x31\x01"  # an EXR now


def test_blender_dying_mid_pass_names_pass_and_frame_and_keeps_finished_frames(tmp_path, shot, fake_scene):
    scene = fake_scene(geometry={"1": "a", "2": "b", "3": "c"}, die={"pass": "W", "frame": 2})
    r = run(*shot(scene, "--passes", tmp_path / "p", "-q"))
    assert r.exit_code == 1, r.output
    assert "Blender died while rendering pass W frame 2 (exit -11); the frames before it are kept" in r.output
    assert "Rendering W" in r.output  # Blender's own last lines
    assert sorted(os.listdir(tmp_path / "p" / "W")) == ["W.0001.exr"]
    assert not (tmp_path / "p" / "shot.toml").exists()


def test_the_scripts_errors(tmp_path, shot, fake_scene):
    r = run(*shot(fake_scene(bad_input="Floor: cannot open the scene"), "-q"))
    assert r.exit_code == 2 and "scene.blend: Floor: cannot open the scene" in r.output
    r = run(*shot(fake_scene(script_error=True), "-q"))
    assert r.exit_code == 1 and "the scene script failed in Blender" in r.output and "KeyError" in r.output
    assert "Traceback" not in r.output and "full log:" in r.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--object", "Flor:reflection=0.5"), "--object: no object named 'Flor'; the objects are 'Floor'"),
        (("--object", "Floor:reflection=1.5"), "reflection must be in [0, 1], not 1.5"),
        (("--object", "Floor:transmission=-0.1"), "transmission must be in [0, 1]"),
        (("--object", "Floor:ior=0"), "ior must be > 0, not 0"),
        (("--camera", "Top"), "--camera: no camera named 'Top'; the cameras are 'Camera'"),
        (("--resolution", "100x100"), "T0 painting: 16x8 is not the camera's aspect (100x100"),
        (("--resolution", "100"), "--resolution: give WIDTHxHEIGHT"),
        (("--light-painting", "sun=x.png"), "T1_sun painting: no such file"),
        (("--light-filter", "key=blur"), "--light-filter gives a light its own W chain: it needs --lights separate"),
        (
            ("--lights", "separate", "--light-filter", "sun=blur"),
            "--light-filter: no light named 'sun'; the lights are key",
        ),
    ],
)
def test_bad_input_is_exit_2_and_names_it(shot, fake_scene, tmp_path, args, message):
    r = run(*shot(fake_scene(), "--passes", tmp_path / "p", *args))
    assert r.exit_code == 2, r.output
    assert message in r.output
    assert not (tmp_path / "p").exists()


def test_no_camera_missing_files_and_no_blender(tmp_path, shot, fake_scene, paintings, monkeypatch):
    r = run(*shot(fake_scene(camera=None, cameras=[]), "-q"))
    assert r.exit_code == 2 and "the scene has no camera" in r.output
    r = run(*shot(tmp_path / "missing.blend"))
    assert r.exit_code == 2 and "missing.blend: the scene file does not exist" in r.output
    r = run(*shot(tmp_path / "scene.max"))
    assert r.exit_code == 2 and "not a scene file Blender reads" in r.output
    t0, _ = paintings
    r = run(fake_scene(), "--t0-painting", t0, "--t1-painting", tmp_path / "nope.png")
    assert r.exit_code == 2 and "nope.png: T1 painting: no such file" in r.output
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    r = run(fake_scene(), "--t0-painting", t0, "--t1-painting", t0)
    assert r.exit_code == 2 and "no Blender found" in r.output
    assert "bary-comp scene --setup" in r.output and "apt-get install blender" in r.output
    r = run(fake_scene(), "--t0-painting", t0, "--t1-painting", t0, "--blender", tmp_path / "blender")
    assert r.exit_code == 2 and "--blender:" in r.output and "does not exist" in r.output


def test_an_existing_output_is_refused_before_blender_starts(tmp_path, shot, fake_scene, fake_blender):
    (tmp_path / "o.mp4").write_bytes(b"x")
    r = run(*shot(fake_scene(), "-o", tmp_path / "o.mp4"))
    assert r.exit_code == 2 and "already exist" in r.output
    assert fake_blender.rendered() == []


def test_a_scene_recipe_and_the_command_line_over_it(tmp_path, shot, fake_scene, paintings, fake_blender):
    scene = fake_scene(w=0.5, objects=[{"name": "water", "type": "MESH", "properties": {}}])
    t0, t1 = paintings
    recipe = tmp_path / "shot-scene.toml"
    recipe.write_text(
        f'version = 1\n[scene]\nscene = "{scene.name}"\nt0_painting = "{t0.name}"\nt1_painting = "{t1.name}"\n'
        'passes = "recipe-passes"\nsamples = 2\n[objects.water]\nreflection = 0.6\n'
        '[output]\npath = "out/c.####.exr"\n',
        encoding="utf-8",
    )
    r = run(recipe, "--blender-python", fake_blender.path, "-q", "--samples", "3")
    assert r.exit_code == 0, r.output
    assert sorted(os.listdir(tmp_path / "out")) == ["c.0001.exr", "c.0002.exr", "c.0003.exr"]
    assert {e["samples"] for e in fake_blender.entries()} == {3}
    assert (tmp_path / "recipe-passes" / "shot.toml").exists()
    bad = tmp_path / "bad.toml"
    bad.write_text('[scene]\nscene = "s.blend"\nengine = "povray"\n[objects.water]\nior = 0\n', encoding="utf-8")
    r = run(bad)
    assert r.exit_code == 2
    assert "line 3: scene.engine: must be one of cycles, eevee" in r.output and "line 5: objects.water.ior" in r.output


def test_blender_addon_zips_the_inside(tmp_path):
    import zipfile

    out = tmp_path / "bary_comp_scene.zip"
    r = CliRunner().invoke(APP, ["blender-addon", "-o", str(out)])
    assert r.exit_code == 0, r.output
    names = zipfile.ZipFile(out).namelist()
    assert "bary_comp_scene/__init__.py" in names and "bary_comp_scene/main.py" in names
    assert all(n.startswith("bary_comp_scene/") and "__pycache__" not in n for n in names)
    r = CliRunner().invoke(APP, ["blender-addon", "-o", str(out)])
    assert r.exit_code == 2 and "--overwrite" in r.output


def test_setup_when_ready_does_nothing_and_exits(private_cache):
    from bary_comp.scene.setup import READY, env_dir, env_python

    env_python(env_dir()).parent.mkdir(parents=True)
    env_python(env_dir()).write_text("")
    (env_dir() / READY).write_text("5.0.1\n")
    r = run("--setup")
    assert r.exit_code == 0 and f"ready: Blender 5.0.1 in {env_dir()}" in r.output


def test_no_scene_is_a_usage_error():
    r = run()
    assert r.exit_code == 2 and "give SCENE" in r.output


def test_save_recipe_writes_the_scene_recipe_of_the_command_line(tmp_path, shot, fake_scene):
    from bary_comp.recipe.scene import load_scene_recipe

    scene = fake_scene()
    saved = tmp_path / "saved.toml"
    args = shot(scene, "--passes", tmp_path / "p", "--w-samples", "8", "--object", "Floor:reflection=0.3", "-q")
    assert run(*args, "--save-recipe", saved, "-w", "blur=sigma_px=1").exit_code == 0
    recipe = load_scene_recipe(saved)
    assert recipe.scene.w_samples == 8 and recipe.objects["Floor"].reflection == 0.3
    assert recipe.scene.passes == str(tmp_path / "p") and recipe.chain is not None
    again = run(saved, "--blender-python", shot(scene)[-1], "-q", "--json")
    assert again.exit_code == 0, again.output
    assert json.loads(again.stdout)["scene"]["rendered"] == {}  # the same passes: all in the cache
