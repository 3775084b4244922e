"""A tonal ramp through the real pipeline: N paintings along one weight give
C = sum_k B_k(W) P_k with the hat functions at the knots; two paintings at (0, 1) are the
three-input render."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.pipeline.inputs import Ramp, ramp_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan, make_plan_for, plan_for
from bary_comp.pipeline.runner import FrameStages, run_plan
from tests.exrfiles import stored, write_exr
from tests.imagefiles import read_file
from tests.pipeline.lights_refs import ramp_reference

KNOTS = (0.0, 0.4, 1.0)


def write_ramp(root, count, w):
    """``count`` float EXR paintings P0/ ... and the weight ``w`` (one frame, frame 1)."""
    rng = np.random.default_rng(4)
    paintings = []
    for k in range(count):
        write_exr(root / f"P{k}" / "p.0001.exr", rng.uniform(0, 2, (8, 10, 3)).astype(np.float32), pixel_type="float")
        paintings.append(str(root / f"P{k}"))
    write_exr(root / "W" / "w.0001.exr", w.astype(np.float32), pixel_type="float")
    return paintings, str(root / "W")


def test_a_three_painting_ramp_equals_the_hat_functions(tmp_path):
    rng = np.random.default_rng(9)
    w = rng.uniform(-0.2, 1.2, (8, 10, 3))
    w[0, :3] = np.array(KNOTS)[:, None]  # pixel (0, k) at knot k: that knot's painting
    paintings, weight = write_ramp(tmp_path, 3, w)
    plan = make_plan_for(
        ramp_inputs(paintings, weight, Ramp(KNOTS), RenderOptions()),
        str(tmp_path / "o" / "c.####.exr"),
        RenderOptions(exr_type="float"),
    )
    assert list(plan.inputs) == ["P0", "P1", "P2", "W"]
    run_plan(plan)
    stored_p = [stored(f"{p}/p.0001.exr") for p in paintings]
    got = stored(tmp_path / "o" / "c.0001.exr")
    np.testing.assert_allclose(
        got, ramp_reference(stored_p, stored(f"{weight}/w.0001.exr"), KNOTS), rtol=1e-5, atol=1e-6
    )
    for k in range(3):
        np.testing.assert_allclose(got[0, k], stored_p[k][0, k], rtol=1e-6)


def test_a_one_channel_weight_drives_every_channel(tmp_path):
    w = np.random.default_rng(2).uniform(0, 1, (8, 10, 1))
    paintings, weight = write_ramp(tmp_path, 3, w)
    run_plan(
        make_plan_for(
            ramp_inputs(paintings, weight, Ramp(KNOTS), RenderOptions()),
            str(tmp_path / "o" / "c.####.exr"),
            RenderOptions(exr_type="float"),
        )
    )
    stored_p = [stored(f"{p}/p.0001.exr") for p in paintings]
    want = ramp_reference(stored_p, stored(f"{weight}/w.0001.exr"), KNOTS)
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.0001.exr"), want, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("basis", ["linear", "bernstein"])
def test_two_paintings_at_zero_and_one_are_the_three_input_render(tmp_path, basis):
    w = np.random.default_rng(3).uniform(-0.2, 1.2, (8, 10, 3))
    (p0, p1), weight = write_ramp(tmp_path, 2, w)
    options = RenderOptions(chain="gamma=2")
    run_plan(make_plan(p0, p1, weight, str(tmp_path / "three" / "c.####.png"), options))
    inputs = ramp_inputs([p0, p1], weight, Ramp((0, 1), basis), options)
    run_plan(make_plan_for(inputs, str(tmp_path / "ramp" / "c.####.png"), options))
    np.testing.assert_array_equal(
        read_file(tmp_path / "ramp" / "c.0001.png"), read_file(tmp_path / "three" / "c.0001.png")
    )


def test_equal_paintings_give_that_painting(tmp_path):
    w = np.random.default_rng(5).uniform(0, 1, (8, 10, 3))
    paintings, weight = write_ramp(tmp_path, 1, w)
    run_plan(
        make_plan_for(
            ramp_inputs(paintings * 3, weight, Ramp(KNOTS), RenderOptions()),
            str(tmp_path / "o" / "c.####.exr"),
            RenderOptions(exr_type="float"),
        )
    )
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.0001.exr"), stored(f"{paintings[0]}/p.0001.exr"), rtol=1e-6)


def test_the_stages_of_a_ramp(tmp_path):
    w = np.random.default_rng(6).uniform(-1, 2, (8, 10, 3))
    paintings, weight = write_ramp(tmp_path, 3, w)
    stages = FrameStages(plan_for(ramp_inputs(paintings, weight, Ramp(KNOTS), RenderOptions()))).stages(1)
    assert len(stages["paintings"]) == 2 and len(stages["weights"]) == len(stages["weights_filtered"]) == 1
    np.testing.assert_array_equal(stages["w"], stored(f"{weight}/w.0001.exr"))
    np.testing.assert_array_equal(stages["w_filtered"], np.clip(stored(f"{weight}/w.0001.exr"), 0, 1))


def test_two_paintings_at_other_knots_follow_the_hats(tmp_path):
    w = np.random.default_rng(8).uniform(0, 1, (8, 10, 3))
    paintings, weight = write_ramp(tmp_path, 2, w)
    inputs = ramp_inputs(paintings, weight, Ramp((0.25, 0.75)), RenderOptions())
    run_plan(make_plan_for(inputs, str(tmp_path / "o" / "c.####.exr"), RenderOptions(exr_type="float")))
    stored_p = [stored(f"{p}/p.0001.exr") for p in paintings]
    want = ramp_reference(stored_p, stored(f"{weight}/w.0001.exr"), (0.25, 0.75))
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.0001.exr"), want, rtol=1e-5, atol=1e-6)
