"""Requests built from the options and a scene's description, and the checks made before Blender."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bary_comp.errors import InputError, UsageError
from bary_comp.objects import ObjectSettings
from bary_comp.recipe.scene_model import SceneOptions
from bary_comp.scene.request import (
    OBJECT_DEFAULTS,
    light_pass_names,
    plan_job,
    read_painting,
    render_request,
)
from bary_comp.settings import PaintingSpace, Projection, SceneLights
from tests.imagefiles import write_file
from tests.scene.descriptions import description


@pytest.fixture
def painted(tmp_path):
    """T0 and T1 at 128x72 (the described camera's 64x36, twice the size)."""
    t0 = write_file(tmp_path / "t0.png", np.full((72, 128, 3), 40, np.uint8))
    t1 = write_file(tmp_path / "t1.exr", np.full((72, 128, 3), 0.7, np.float32))
    return {
        "T0": read_painting("T0", str(t0), None, "--t0-painting-colorspace"),
        "T1": read_painting("T1", str(t1), None, "--t1-painting-colorspace"),
    }


def test_painting_spaces_come_from_the_file_and_its_bytes_are_its_digest(painted):
    import hashlib

    assert painted["T0"].space == PaintingSpace.srgb and painted["T1"].space == PaintingSpace.linear
    assert painted["T0"].entry()["colourspace"] == "sRGB" and painted["T1"].entry()["colourspace"] == "Linear"
    assert painted["T0"].digest == hashlib.sha256(Path(painted["T0"].path).read_bytes()).hexdigest()
    assert (painted["T0"].width, painted["T0"].height) == (128, 72)


def test_a_missing_unreadable_or_folder_painting_is_named(tmp_path):
    with pytest.raises(InputError, match="T0 painting: no such file") as info:
        read_painting("T0", str(tmp_path / "nope.png"), None, "--t0-painting-colorspace")
    assert info.value.path == str(tmp_path / "nope.png") and info.value.exit_code == 2
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not a png at all")
    with pytest.raises(InputError, match="T1 painting") as info:
        read_painting("T1", str(bad), None, "--t1-painting-colorspace")
    assert info.value.path == str(bad)
    with pytest.raises(InputError, match="a folder"):
        read_painting("T1", str(tmp_path), None, "--t1-painting-colorspace")


def test_light_names_map_to_pass_names_by_the_documented_rule():
    names = ["key light", "key_light", "rim/2", "world", "", "ключ", "a.b-c_D9"]
    assert light_pass_names(names) == {
        "key light": "key_light",
        "key_light": "key_light-2",
        "rim/2": "rim_2",
        "world": "world-2",  # W_world is the world's own
        "": "_",
        "ключ": "____",
        "a.b-c_D9": "a.b-c_D9",
    }


@settings(max_examples=200)
@given(st.lists(st.text(max_size=8), max_size=8, unique=True))
def test_pass_names_are_distinct_safe_and_never_the_worlds(names):
    parts = light_pass_names(names)
    assert len(set(parts.values())) == len(names)
    assert all(p and all(c.isascii() and (c.isalnum() or c in "_.-") for c in p) for p in parts.values())
    assert "world" not in parts.values()


def test_objects_resolve_command_line_over_recipe_over_properties_over_defaults(painted):
    job = plan_job(
        SceneOptions(scene="scene.blend"),
        description(),
        paintings=painted,
        recipe_objects={"Floor": ObjectSettings(reflection=0.3, ior=1.2), "Ball": ObjectSettings(transmission=0.5)},
        cli_objects={"Floor": ObjectSettings(ior=1.33), "Ball": ObjectSettings(colour=(1.0, 0.5, 0.25))},
    )
    floor, ball = job.objects["Floor"], job.objects["Ball"]
    assert (floor.reflection, floor.ior, floor.transmission) == (0.3, 1.33, 0.0)  # recipe over bary_reflection 0.6
    assert (ball.transmission, ball.colour, ball.reflection, ball.fresnel) == (0.5, (1.0, 0.5, 0.25), 0.0, False)
    props_only = plan_job(SceneOptions(scene="scene.blend"), description(), paintings=painted)
    assert props_only.objects["Floor"].reflection == 0.6
    assert props_only.objects["Ball"] == OBJECT_DEFAULTS


def test_an_unknown_object_lists_the_objects_there_are(painted):
    with pytest.raises(UsageError, match=r"--object: no object named 'Flor'; the objects are 'Ball', 'Floor'"):
        plan_job(
            SceneOptions(scene="s.blend"), description(), paintings=painted, cli_objects={"Flor": ObjectSettings()}
        )
    with pytest.raises(UsageError, match=r"shot.toml: \[objects\]: no object named 'x'"):
        plan_job(
            SceneOptions(scene="s.blend"),
            description(),
            paintings=painted,
            recipe_objects={"x": ObjectSettings()},
            recipe="shot.toml",
        )


def test_a_bad_custom_property_names_the_object(painted):
    bad = description(objects=[{"name": "Floor", "type": "MESH", "properties": {"bary_reflection": 1.5}}])
    with pytest.raises(UsageError, match=r"s.blend: object 'Floor'.*reflection must be in \[0, 1\], not 1.5"):
        plan_job(SceneOptions(scene="s.blend"), bad, paintings=painted)


def test_no_camera_and_an_unknown_camera_are_errors(painted):
    with pytest.raises(InputError, match="the scene has no camera") as info:
        plan_job(SceneOptions(scene="s.blend"), description(camera=None, cameras=[]), paintings=painted)
    assert info.value.path == "s.blend"
    with pytest.raises(InputError, match=r"--camera: no camera named 'Top'; the cameras are 'Camera', 'Side'"):
        plan_job(SceneOptions(scene="s.blend", camera="Top"), description(), paintings=painted)
    with pytest.raises(InputError, match="--projection-camera: no camera named 'Top'"):
        plan_job(
            SceneOptions(scene="s.blend", projection=Projection.sticky, projection_camera="Top"),
            description(),
            paintings=painted,
        )


def test_a_painting_of_another_aspect_than_the_camera_is_an_error(painted, tmp_path):
    square = write_file(tmp_path / "square.png", np.zeros((64, 64, 3), np.uint8))
    odd = {**painted, "T1": read_painting("T1", str(square), None, "--t1-painting-colorspace")}
    with pytest.raises(InputError, match=r"T1 painting: 64x64 is not the camera's aspect \(64x36") as info:
        plan_job(SceneOptions(scene="s.blend"), description(), paintings=odd)
    assert info.value.path == str(square)
    # --resolution changes the camera's aspect; within a pixel of the render's size is the same aspect
    plan_job(SceneOptions(scene="s.blend", resolution=(36, 36)), description(), paintings=odd | {"T0": odd["T1"]})
    near = write_file(tmp_path / "near.png", np.zeros((73, 128, 3), np.uint8))
    plan_job(
        SceneOptions(scene="s.blend"),
        description(),
        paintings={**painted, "T0": read_painting("T0", str(near), None, "x")},
    )


def test_separate_lights_give_a_pass_per_light_the_world_and_each_light_painting(painted, tmp_path):
    own = read_painting("T1_rim", str(painted["T1"].path), None, "--light-painting")
    job = plan_job(
        SceneOptions(scene="s.blend", lights=SceneLights.separate),
        description(),
        paintings=painted,
        light_paintings={"rim": own},
    )
    assert [p.name for p in job.passes] == ["T0", "T1", "W", "W_key_light", "W_rim", "W_world", "T1_rim"]
    entries = {p.name: p.entry() for p in job.passes}
    assert entries["W_key_light"] == {"name": "W_key_light", "kind": "weight", "lights": ["key light"], "world": False}
    assert entries["W_world"] == {"name": "W_world", "kind": "weight", "lights": [], "world": True}
    assert entries["W"]["lights"] is None
    assert entries["T1_rim"] == {"name": "T1_rim", "kind": "painting", "painting": "T1_rim"}
    assert job.light_names == {"key_light": "key light", "rim": "rim"}
    with pytest.raises(UsageError, match="--light-painting: no light named 'sun'; the lights are 'key light', 'rim'"):
        plan_job(
            SceneOptions(scene="s.blend", lights=SceneLights.separate),
            description(),
            paintings=painted,
            light_paintings={"sun": own},
        )
    with pytest.raises(UsageError, match="needs --lights separate"):
        plan_job(SceneOptions(scene="s.blend"), description(), paintings=painted, light_paintings={"rim": own})


def test_no_parts_to_separate_is_an_error(painted):
    dark = description(lights=[], world_emits=False)
    with pytest.raises(InputError, match="no lights and its world emits no light"):
        plan_job(SceneOptions(scene="s.blend", lights=SceneLights.separate), dark, paintings=painted)


def test_the_render_request_follows_the_protocol(painted, tmp_path):
    options = SceneOptions(
        scene="s.blend", samples=8, w_samples=64, seed=3, projection=Projection.sticky, projection_frame=2
    )
    job = plan_job(options, description(), paintings=painted, frames=[2, 3])
    t0, t1, w = job.passes
    request = render_request(job, [(w, [2, 3]), (t0, [2]), (t1, [3])], str(tmp_path))
    assert json.loads(json.dumps(request)) == request
    assert request["action"] == "render" and request["protocol"] == 1 and request["frames"] == [2, 3]
    assert request["render"]["samples"] == 8 and request["render"]["seed"] == 3
    assert [(p["name"], p["samples"], p["frames"]) for p in request["passes"]] == [
        ("W", 64, [2, 3]),
        ("T0", 8, [2]),
        ("T1", 8, [3]),
    ]
    assert request["projection"] == {"mode": "sticky", "camera": "Camera", "frame": 2}
    assert set(request["paintings"]) == {"T0", "T1"} and request["paintings"]["T1"]["colourspace"] == "Linear"
    assert request["objects"]["Floor"] == {
        "reflection": 0.6,
        "transmission": 0.0,
        "ior": 1.45,
        "fresnel": False,
        "colour": [1.0, 1.0, 1.0],
    }
    assert request["resolution"] == [64, 36] and request["camera"] == "Camera" and request["backdrop"] == "painting"
    only_w = render_request(job, [(w, [2])], str(tmp_path))
    assert only_w["paintings"] == {} and only_w["frames"] == [2]


def test_the_light_rig_is_the_default_of_an_unlit_scene_only(painted):
    from bary_comp.scene.cache import frame_keys
    from bary_comp.settings import LightRig

    unlit = description(lights=[], world_emits=False, frame_start=2, frame_end=5)
    job = plan_job(SceneOptions(scene="s.glb"), unlit, paintings=painted)
    assert job.light_rig == LightRig.sun_arc
    request = render_request(job, [(p, job.frames) for p in job.passes], "/tmp/out")
    assert request["light_rig"] == {"kind": "sun-arc", "first_frame": 2, "last_frame": 5}
    keys = frame_keys(job)
    # the rig moves what the digests cannot see: W per frame; T0 and T1 stay shared
    assert len({keys[("W", f)] for f in job.frames}) == 4
    unlit_still = description(
        lights=[],
        world_emits=False,
        frame_end=2,
        digests={"geometry": dict.fromkeys("12", "g"), "lighting": dict.fromkeys("12", "l")},
    )
    still = frame_keys(plan_job(SceneOptions(scene="s.glb"), unlit_still, paintings=painted))
    assert still[("T0", 1)] == still[("T0", 2)] and still[("W", 1)] != still[("W", 2)]
    lit = plan_job(SceneOptions(scene="s.blend"), description(), paintings=painted)
    assert lit.light_rig == LightRig.none
    assert render_request(lit, [(p, lit.frames) for p in lit.passes], "/tmp/out")["light_rig"] is None
    forced = plan_job(SceneOptions(scene="s.blend", light_rig=LightRig.sun_arc), description(), paintings=painted)
    assert forced.light_rig == LightRig.sun_arc
    with pytest.raises(UsageError, match="light rig"):
        plan_job(
            SceneOptions(scene="s.blend", light_rig=LightRig.sun_arc, lights=SceneLights.separate),
            description(),
            paintings=painted,
        )
