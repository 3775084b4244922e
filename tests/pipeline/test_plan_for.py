"""The pre-flight of any inputs (plan_for): every input checked, every problem of a stage listed
at once with the input's label and file, exit 2, nothing written."""

from __future__ import annotations

import os

import numpy as np
import pytest

from bary_comp.errors import BaryCompError, InputError, UsageError
from bary_comp.pipeline.inputs import Light, Ramp, light_inputs, ramp_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan_for, plan_for
from tests.exrfiles import write_exr
from tests.pipeline.lights_refs import write_inputs


def problems(exc: BaryCompError) -> list[str]:
    return [str(e) for e in getattr(exc, "problems", None) or [exc]]


def test_lights_that_differ_from_the_base_are_all_listed(tmp_path):
    base, (key, rim, fill) = write_inputs(tmp_path, ["key", "rim", "fill"])
    for f in (1, 2, 3, 4):  # the rim light's painting is smaller than the base
        write_exr(f"{rim.painting}/x.{f:04d}.exr", np.zeros((6, 8, 3), np.float32), pixel_type="float")
    os.remove(f"{fill.weight}/x.0004.exr")  # the fill light's weight lacks the last frame
    out = tmp_path / "out" / "c.####.exr"
    with pytest.raises(InputError) as caught:
        make_plan_for(light_inputs(base, [key, rim, fill], RenderOptions()), str(out))
    assert caught.value.exit_code == 2
    found = problems(caught.value)
    assert any(p.startswith(f"{rim.painting}/x.0001.exr: T1:rim: 8x6 differs from T0's 16x12") for p in found), found
    assert any("W:fill lacks frames 4 (it has 1-3)" in p and fill.weight in p for p in found), found
    assert not out.parent.exists()


def test_a_bad_chain_and_a_missing_input_are_listed_together(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    lights = [
        Light("key", key.painting, key.weight, chain="nosuchfilter"),
        Light("rim", rim.painting, str(tmp_path / "nowhere")),
    ]
    with pytest.raises(BaryCompError) as caught:
        plan_for(light_inputs(base, lights, RenderOptions()))
    found = problems(caught.value)
    assert len(found) == 2 and caught.value.exit_code == 2
    assert found[0].startswith("W:key's W chain: ") and "nosuchfilter" in found[0]
    assert "nowhere" in found[1]


def test_a_chain_per_weight_is_checked_against_the_frame(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    lights = [key, Light("rim", rim.painting, rim.weight, chain="crop=w_px=99")]
    with pytest.raises(UsageError, match="W:rim's W chain"):
        plan_for(light_inputs(base, lights, RenderOptions()))


def test_two_lights_of_one_name_are_refused(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    with pytest.raises(UsageError, match="inputs named twice: T1:key, W:key"):
        plan_for(light_inputs(base, [key, Light("key", rim.painting, rim.weight)], RenderOptions()))


@pytest.mark.parametrize(
    "count, knots, message",
    [
        (1, (0,), "a ramp needs two or more paintings, got 1"),
        (3, (0, 1), "--knots: 2 knot(s) for 3 paintings"),
        (3, (0, 0.6, 0.4), "--knots must increase strictly, got 0,0.6,0.4"),
        (3, (0, 0.5, 0.5), "--knots must increase strictly"),
    ],
)
def test_a_bad_ramp_is_refused_with_the_other_problems(tmp_path, count, knots, message):
    base, (light,) = write_inputs(tmp_path, ["key"], frames=(1,))
    inputs = ramp_inputs([base] * count, str(tmp_path / "no_w"), Ramp(knots), RenderOptions())
    with pytest.raises(BaryCompError) as caught:
        plan_for(inputs)
    found = problems(caught.value)
    assert caught.value.exit_code == 2 and len(found) == 2, found
    assert message in found[0] and "no_w" in found[1]


def test_a_bad_policy_or_basis_is_refused(tmp_path):
    base, (light,) = write_inputs(tmp_path, ["key"], frames=(1,))
    with pytest.raises(UsageError, match="--weights must be normalize, clamp or free, got 'sum'"):
        plan_for(light_inputs(base, [light], RenderOptions()), RenderOptions(weights="sum"))
    with pytest.raises(UsageError, match="--basis must be linear or bernstein"):
        plan_for(ramp_inputs([base, light.painting], light.weight, Ramp((0, 1), "cubic"), RenderOptions()))


def test_alpha_of_a_painting_and_of_a_weight(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    rgba = np.full((12, 16, 4), 0.5, np.float32)
    write_exr(f"{rim.painting}/x.0001.exr", rgba, pixel_type="float")
    write_exr(f"{key.weight}/x.0001.exr", rgba, pixel_type="float")
    plan = plan_for(light_inputs(base, [key, rim], RenderOptions()))
    assert plan.has_alpha  # a painting's alpha is blended ...
    assert "W:key's alpha is ignored: its colour channels are the weights" in plan.notes  # ... a weight's is not


def test_one_channel_inputs_keep_their_name_or_say_why_not(tmp_path):
    for folder, name in (("T0", "Z"), ("T1_key", "Z"), ("T1_rim", "G"), ("W_key", "Y"), ("W_rim", "Y")):
        write_exr(tmp_path / folder / "x.0001.exr", np.zeros((4, 4, 1), np.float32), channels=[name])
    lights = [Light(n, str(tmp_path / f"T1_{n}"), str(tmp_path / f"W_{n}")) for n in ("key", "rim")]
    plan = plan_for(light_inputs(str(tmp_path / "T0"), lights, RenderOptions()))
    assert plan.colour_names == ("Y",)
    assert "T0's channel is 'Z', T1:key's 'Z' and T1:rim's 'G': the output channel is named 'Y'" in plan.notes
    same = plan_for(light_inputs(str(tmp_path / "T0"), lights[:1] * 1, RenderOptions()))
    assert same.colour_names == ("Z",)


def test_files_several_inputs_share_have_their_headers_read_once(tmp_path, monkeypatch):
    # The lights of one multilayer W (light groups) name the same files.
    import bary_comp.pipeline.plan as plan_module

    base, (key,) = write_inputs(tmp_path, ["key"])
    lights = [Light("key", key.painting, key.weight), Light("rim", key.painting, key.weight)]
    reads: list[str] = []
    real = plan_module.read_props

    def counted(path, **kwargs):
        reads.append(path)
        return real(path, **kwargs)

    monkeypatch.setattr(plan_module, "read_props", counted)
    plan = plan_for(light_inputs(base, lights, RenderOptions()), RenderOptions())
    assert sorted(reads) == sorted(set(reads))
    assert len(reads) == 3 * len(plan.frames)  # T0, the painting and the weight: each file once
    assert plan.inputs["W:rim"].props == plan.inputs["W:key"].props
