"""inspect for any inputs: one block per painting and weight with its light or knot, the chains of
every weight, and the pre-flight's problems naming the input."""

from __future__ import annotations

import numpy as np

from bary_comp.lookdev.inspect import format_report, inspect_for
from bary_comp.pipeline.inputs import Light, Ramp, light_inputs, ramp_inputs
from bary_comp.pipeline.options import RenderOptions
from tests.exrfiles import write_exr
from tests.pipeline.lights_refs import write_inputs


def test_every_light_has_its_blocks(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1, 2, 3))
    lights = [Light("key", key.painting, key.weight, chain="temporal=radius_frames=1"), rim]
    report = inspect_for(light_inputs(base, lights, RenderOptions()), RenderOptions(frames="2"))
    assert list(report.inputs) == ["T0", "T1:key", "T1:rim", "W:key", "W:rim"] and report.exit_code == 0
    text = format_report(report)
    assert f"T1:rim: {rim.painting}\n  light    rim\n" in text
    assert f"W:key: {key.weight}\n  light    key\n" in text
    assert "  lights   2, weights normalize\n" in text
    assert "  W:key chain  temporal=radius_frames=1 (reads W:key frames 1-3)\n" in text
    assert "  W:rim chain  (none)\n" in text
    data = report.to_dict()
    assert data["inputs"]["W:rim"]["light"] == "rim" and "light" not in data["inputs"]["T0"]
    assert [(w["input"], w["frames_read"]) for w in data["render"]["weights"]] == [("W:key", "1-3"), ("W:rim", "2")]


def test_a_ramp_shows_its_knots(tmp_path):
    base, (a, b) = write_inputs(tmp_path, ["a", "b"], frames=(1,))
    inputs = ramp_inputs([base, a.painting, b.painting], a.weight, Ramp((0, 0.4, 1)), RenderOptions())
    text = format_report(inspect_for(inputs))
    assert f"P1: {a.painting}\n  knot     0.4 (the ramp's painting at W = 0.4)\n" in text
    assert "  ramp     knots 0,0.4,1, linear basis\n" in text


def test_a_light_of_another_size_is_a_problem_naming_it(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    write_exr(f"{rim.weight}/x.0001.exr", np.zeros((6, 8, 3), np.float32), pixel_type="float")
    report = inspect_for(light_inputs(base, [key, rim], RenderOptions()))
    assert report.exit_code == 2
    assert report.problems == [
        f"{rim.weight}/x.0001.exr: W:rim: 8x6 differs from T0's 16x12 ({base}/x.0001.exr) (display window)"
    ]
