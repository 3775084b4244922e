"""What the tuner hands on for several lights and a ramp: the render command line it prints
(``/api/command``) and the recipe Save writes (``/api/save`` with ``target: recipe``) render, run
as ``bary-comp`` in a subprocess, the pixels of the tuner's exact view at full resolution."""

import json
import shlex
import subprocess
import sys
from urllib.parse import urlencode

import numpy as np
import pytest

from bary_comp.pipeline.inputs import Ramp, light_inputs, ramp_inputs
from bary_comp.pipeline.options import RenderOptions
from tests.lookdev.test_tune import decode_png
from tests.lookdev.test_tune_lights import InputsTuner
from tests.pipeline.lights_refs import write_inputs

FRAME = 2


def bary_comp(words, tmp_path, name):
    """Runs ``bary-comp WORDS -o OUT --frames FRAME`` and returns the PNG frame it wrote."""
    out = tmp_path / name / "c.####.png"
    cmd = [sys.executable, "-m", "bary_comp", *words, "-o", str(out), "--frames", str(FRAME)]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, (cmd, done.stderr)
    return decode_png((tmp_path / name / f"c.{FRAME:04d}.png").read_bytes())


def printed_words(command):
    """The printed command's words after ``bary-comp``, its ``-o out.mp4`` left out (the test
    names a PNG sequence)."""
    words = shlex.split(command)
    assert words[0] == "bary-comp" and "-o" in words
    at = words.index("-o")
    assert words[at + 1] == "out.mp4"
    return words[1:at] + words[at + 2 :]


def check_hand_on(tuner, tmp_path, look_query, recipe_body):
    """The tuner's exact composite of ``look_query`` equals, within one code value, the render
    of its printed command and of the recipe Save writes of the same look."""
    status, _, body = tuner.get("/render?" + urlencode({"frame": FRAME, "full": 1, **look_query}))
    assert status == 200, body
    shown = decode_png(body).astype(np.int16)
    status, _, body = tuner.get("/api/command?" + urlencode(look_query))
    assert status == 200, body
    command = json.loads(body)["command"]
    by_command = bary_comp(printed_words(command), tmp_path, "by_command").astype(np.int16)
    assert shown.shape == by_command.shape and np.abs(shown - by_command).max() <= 1, command

    recipe = tmp_path / "look.recipe.toml"
    assert not recipe.exists()  # nothing is written without Save
    status, _, body = tuner.request(
        "POST",
        "/api/save",
        json.dumps({"target": "recipe", **recipe_body}).encode(),
        {"Content-Type": "application/json"},
    )
    assert status == 200, body
    assert json.loads(body)["saved"] == str(recipe) and not (tmp_path / "look.toml").exists()
    by_recipe = bary_comp(["render", str(recipe)], tmp_path, "by_recipe").astype(np.int16)
    assert np.abs(shown - by_recipe).max() <= 1
    return command


def test_two_lights_with_their_own_chains(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1, 2, 3))
    tuner = InputsTuner(light_inputs(base, [key, rim], RenderOptions()), tmp_path)
    try:
        chains = ["hue=shift_deg=40,saturation=factor=0.5", "invert,blur=sigma_px=1.5"]
        command = check_hand_on(tuner, tmp_path, {"chains": json.dumps(chains)}, {"chains": chains})
    finally:
        tuner.close()
    words = shlex.split(command)
    assert words.count("--light") == 2 and words.count("--light-filter") == 2
    assert f"key={key.painting},{key.weight}" in words and "rim=invert,blur=sigma_px=1.5" in words


def test_a_three_painting_ramp_with_moved_knots(tmp_path):
    base, lights = write_inputs(tmp_path, ["a", "b"], frames=(1, 2))
    paintings = [base, lights[0].painting, lights[1].painting]
    ramp = ramp_inputs(paintings, lights[0].weight, Ramp((0.0, 0.5, 1.0)), RenderOptions())
    tuner = InputsTuner(ramp, tmp_path)
    try:
        look = {"chains": json.dumps(["invert"]), "knots": "0.1,0.3,0.8"}
        command = check_hand_on(tuner, tmp_path, look, {"chains": ["invert"], "knots": "0.1,0.3,0.8"})
    finally:
        tuner.close()
    words = shlex.split(command)
    assert words[words.index("--knots") + 1] == "0.1,0.3,0.8" and words[words.index("-w") + 1] == "invert"


@pytest.mark.parametrize(
    "body, message",
    [
        ({"target": "recipe", "chains": "invert"}, "the body must be"),
        ({"target": "recipe", "chains": ["bogus"]}, "unknown filter 'bogus'"),
        ({"target": "recipe", "knots": "0,1"}, "not a ramp"),
    ],
)
def test_a_bad_recipe_save_is_400_and_writes_nothing(tmp_path, body, message):
    base, lights = write_inputs(tmp_path, ["key"], frames=(1,))
    tuner = InputsTuner(light_inputs(base, lights, RenderOptions()), tmp_path)
    try:
        status, _, out = tuner.request(
            "POST", "/api/save", json.dumps(body).encode(), {"Content-Type": "application/json"}
        )
    finally:
        tuner.close()
    assert status == 400 and message in json.loads(out)["error"]
    assert not (tmp_path / "look.recipe.toml").exists()
