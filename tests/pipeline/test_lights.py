"""Several lights through the real pipeline (make_plan_for + run_plan): the files written equal
C = T0 + sum_i W_i (T1_i - T0) of the stored values under each weight policy, one light equals
the three-input render, each weight has its own chain."""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest

from bary_comp.pipeline import banded
from bary_comp.pipeline.inputs import Light, light_inputs, three_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan, make_plan_for, plan_for
from bary_comp.pipeline.runner import FrameStages, run_plan
from tests.exrfiles import stored, write_exr
from tests.imagefiles import read_file
from tests.pipeline.lights_refs import (
    FRAMES,
    lights_reference,
    values,
    write_inputs,
)


def render(inputs, out, **options):
    opts = RenderOptions(exr_type="float", **options)
    return run_plan(make_plan_for(inputs, str(out), opts))


@pytest.mark.parametrize("policy", ["normalize", "clamp", "free"])
def test_three_lights_equal_numpy(tmp_path, policy):
    # The rim light's weight is one grey channel beside two RGB weights.
    base, lights = write_inputs(tmp_path, ["key", "rim", "fill"], weight_channels={"rim": 1})
    inputs = light_inputs(base, lights, RenderOptions())
    summary = render(inputs, tmp_path / "out" / "c.####.exr", weights=policy)
    assert summary.frames_rendered == len(FRAMES)
    for f in FRAMES:
        want = lights_reference(
            values(base, f), [values(x.painting, f) for x in lights], [values(x.weight, f) for x in lights], policy
        )
        got = stored(tmp_path / "out" / f"c.{f:04d}.exr")
        np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-5)


def test_normalize_keeps_every_channel_inside_the_box_of_the_paintings(tmp_path):
    base, lights = write_inputs(tmp_path, ["key", "rim"])
    render(light_inputs(base, lights, RenderOptions()), tmp_path / "out" / "c.####.exr")
    stacks = [values(base, 2)] + [values(x.painting, 2) for x in lights]
    got = stored(tmp_path / "out" / "c.0002.exr")
    eps = 1e-5
    assert (got >= np.minimum.reduce(stacks) - eps).all() and (got <= np.maximum.reduce(stacks) + eps).all()
    # ... which clamp alone does not promise where the weights sum past 1: the data has such pixels.
    render(light_inputs(base, lights, RenderOptions()), tmp_path / "clamp" / "c.####.exr", weights="clamp")
    clamped = stored(tmp_path / "clamp" / "c.0002.exr")
    assert (clamped > np.maximum.reduce(stacks) + eps).any() or (clamped < np.minimum.reduce(stacks) - eps).any()


def test_all_weights_zero_give_the_base(tmp_path):
    base, lights = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    for x in lights:
        write_exr(f"{x.weight}/x.0001.exr", np.zeros((12, 16, 3), np.float32), pixel_type="float")
    render(light_inputs(base, lights, RenderOptions()), tmp_path / "out" / "c.####.exr")
    np.testing.assert_array_equal(stored(tmp_path / "out" / "c.0001.exr"), values(base, 1))


def test_the_order_of_the_lights_does_not_matter(tmp_path):
    base, lights = write_inputs(tmp_path, ["key", "rim", "fill"], frames=(1,))
    render(light_inputs(base, lights, RenderOptions()), tmp_path / "a" / "c.####.exr")
    render(light_inputs(base, lights[::-1], RenderOptions()), tmp_path / "b" / "c.####.exr")
    np.testing.assert_allclose(stored(tmp_path / "a" / "c.0001.exr"), stored(tmp_path / "b" / "c.0001.exr"), atol=1e-6)


@pytest.mark.parametrize("out", ["c.####.exr", "c.####.png"])
def test_one_light_is_the_three_input_render(tmp_path, out):
    base, (light,) = write_inputs(tmp_path, ["key"])
    options = RenderOptions(exr_type="float", chain="temporal=radius_frames=1")
    run_plan(make_plan(base, light.painting, light.weight, str(tmp_path / "three" / out), options))
    one = Light("key", light.painting, light.weight, chain="temporal=radius_frames=1")
    run_plan(make_plan_for(light_inputs(base, [one], options), str(tmp_path / "one" / out), options))
    names = sorted(os.listdir(tmp_path / "three"))
    assert names == sorted(os.listdir(tmp_path / "one")) and len(names) == len(FRAMES)
    for name in names:
        np.testing.assert_array_equal(read_file(tmp_path / "one" / name), read_file(tmp_path / "three" / name))


def test_the_wrappers_plan_what_plan_for_plans(tmp_path):
    base, (light,) = write_inputs(tmp_path, ["key"])
    options = RenderOptions(frames="2-3")
    old = make_plan(base, light.painting, light.weight, str(tmp_path / "a" / "c.####.exr"), options)
    new = make_plan_for(
        three_inputs(base, light.painting, light.weight, options), str(tmp_path / "a" / "c.####.exr"), options
    )
    assert old.specs == new.specs and list(old.inputs) == ["T0", "T1", "W"]
    assert old.output.metadata == new.output.metadata and old.frames == new.frames == (2, 3)


def test_each_weight_has_its_own_chain(tmp_path):
    base, lights = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    key, rim = lights
    inverted = [Light("key", key.painting, key.weight, chain="invert"), rim]
    render(light_inputs(base, inverted, RenderOptions()), tmp_path / "out" / "c.####.exr", weights="clamp")
    want = lights_reference(
        values(base, 1),
        [values(key.painting, 1), values(rim.painting, 1)],
        [1.0 - np.clip(values(key.weight, 1), 0, 1), values(rim.weight, 1)],
        "clamp",
    )
    np.testing.assert_allclose(stored(tmp_path / "out" / "c.0001.exr"), want, rtol=1e-5, atol=1e-5)


def test_a_temporal_chain_reads_neighbours_of_its_own_weight_only(tmp_path):
    base, lights = write_inputs(tmp_path, ["key", "rim"])
    key, rim = lights
    temporal = [Light("key", key.painting, key.weight, chain="temporal=radius_frames=1"), rim]
    plan = plan_for(light_inputs(base, temporal, RenderOptions()), RenderOptions(frames="2"))
    assert sorted(plan.inputs["W:key"].frame_map) == [1, 2, 3]
    assert sorted(plan.inputs["W:rim"].frame_map) == [2]
    assert plan.chain_text == "W:key: temporal=radius_frames=1"


def test_stages_list_every_painting_and_weight(tmp_path):
    base, lights = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    stages = FrameStages(plan_for(light_inputs(base, lights, RenderOptions()))).stages(1)
    assert len(stages["paintings"]) == len(stages["weights"]) == len(stages["weights_filtered"]) == 2
    np.testing.assert_array_equal(stages["paintings"][1], values(lights[1].painting, 1))
    np.testing.assert_array_equal(stages["weights"][0], values(lights[0].weight, 1))
    np.testing.assert_array_equal(stages["t0"], values(base, 1))
    assert stages["w_filtered"] is stages["weights_filtered"][0]
    assert stages["weights_filtered"][0].max() <= 1.0


@pytest.mark.cpu_levels
@pytest.mark.parametrize(
    "chains",
    [
        (None, None),
        ("blur=sigma_px=1.5", "temporal=radius_frames=1,dither=dot_px=3"),
        ("dither=method=atkinson:levels=3", "blur=sigma_px=1.5"),  # one weight whole, one in bands
    ],
    ids=["no-chain", "halo-and-temporal", "whole-and-halo"],
)
def test_banded_lights_equal_whole_frames(tmp_path, monkeypatch, chains):
    monkeypatch.setattr(banded, "BAND_ROWS", 4)  # three bands per 12-row frame
    monkeypatch.setattr(banded, "HALO_FACTOR", 1)
    base, lights = write_inputs(tmp_path, ["key", "rim"])
    lights = [dataclasses.replace(light, chain=c) for light, c in zip(lights, chains, strict=True)]
    inputs = light_inputs(base, lights, RenderOptions())
    render(inputs, tmp_path / "banded" / "c.####.exr")
    monkeypatch.setenv(banded.WHOLE_FRAMES_ENV, "1")
    render(inputs, tmp_path / "whole" / "c.####.exr")
    for f in FRAMES:
        name = f"c.{f:04d}.exr"
        assert (tmp_path / "banded" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes()


def test_the_output_names_every_input(tmp_path):
    base, lights = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    plan = make_plan_for(light_inputs(base, lights, RenderOptions()), str(tmp_path / "o" / "c.####.exr"))
    names = [name for name, _ in plan.output.metadata if name.startswith("bary-comp:") and name[10:11] in "TW"]
    assert names == ["bary-comp:T0", "bary-comp:T1:key", "bary-comp:T1:rim", "bary-comp:W:key", "bary-comp:W:rim"]


@pytest.mark.cpu_levels
def test_chunks_and_resume_of_several_lights_equal_one_run(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"])
    # A temporal chain on one light reaches across the chunk boundary; a pattern on the other.
    lights = [
        Light("key", key.painting, key.weight, chain="temporal=radius_frames=1"),
        Light("rim", rim.painting, rim.weight, chain="dither=method=atkinson:levels=3:seed=2"),
    ]
    inputs = light_inputs(base, lights, RenderOptions())
    render(inputs, tmp_path / "full" / "c.####.exr", jobs=2)
    render(inputs, tmp_path / "chunks" / "c.####.exr", frames="1-2", jobs=1)
    render(inputs, tmp_path / "chunks" / "c.####.exr", frames="3-4", jobs=1)
    names = sorted(os.listdir(tmp_path / "full"))
    assert names == sorted(os.listdir(tmp_path / "chunks")) and len(names) == len(FRAMES)
    for name in names:
        assert (tmp_path / "full" / name).read_bytes() == (tmp_path / "chunks" / name).read_bytes(), name
    (tmp_path / "chunks" / "c.0002.exr").unlink()
    (tmp_path / "chunks" / "c.0003.exr").unlink()
    assert render(inputs, tmp_path / "chunks" / "c.####.exr", skip_existing=True).frames_rendered == 2
    for name in names:
        assert (tmp_path / "full" / name).read_bytes() == (tmp_path / "chunks" / name).read_bytes(), name


def test_several_lights_to_a_video(tmp_path):
    import av

    base, lights = write_inputs(tmp_path, ["key", "rim"])
    inputs = light_inputs(base, lights, RenderOptions())
    render(inputs, tmp_path / "c.mkv")  # FFV1: lossless 8-bit RGB
    render(inputs, tmp_path / "png" / "c.####.png")
    with av.open(str(tmp_path / "c.mkv")) as container:
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    assert len(frames) == len(FRAMES)
    for got, f in zip(frames, FRAMES):
        want = read_file(tmp_path / "png" / f"c.{f:04d}.png")
        assert np.abs(got.astype(int) - want.astype(int)).max() <= 1


def test_one_light_under_free_extrapolates(tmp_path):
    base, (light,) = write_inputs(tmp_path, ["key"], frames=(1,))
    render(light_inputs(base, [light], RenderOptions()), tmp_path / "o" / "c.####.exr", weights="free")
    w = values(light.weight, 1)
    assert w.min() < 0 and w.max() > 1  # the data reaches past both ends
    want = values(base, 1) + w * (values(light.painting, 1) - values(base, 1))
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.0001.exr"), want, rtol=1e-5, atol=1e-5)


def test_nan_and_inf_in_a_light_s_weight_follow_w_s_policy(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    w = np.full((12, 16, 3), 0.25, np.float32)
    w[0, 0], w[0, 1], w[0, 2] = np.nan, np.inf, -np.inf  # as 0, 1 and 0
    write_exr(f"{key.weight}/x.0001.exr", w, pixel_type="float")
    summary = render(light_inputs(base, [key, rim], RenderOptions()), tmp_path / "o" / "c.####.exr")
    assert summary.nonfinite == {1: {"W:key": 9}}
    replaced = np.full((12, 16, 3), 0.25)
    replaced[0, 0], replaced[0, 1], replaced[0, 2] = 0.0, 1.0, 0.0
    want = lights_reference(
        values(base, 1),
        [values(key.painting, 1), values(rim.painting, 1)],
        [replaced, values(rim.weight, 1)],
        "normalize",
    )
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.0001.exr"), want, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("guide", ["t0", "t1", "w"])
def test_guides_are_the_base_the_first_painting_and_the_weight_filtered(tmp_path, guide):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    chain = f"blur=kind=guided:guide={guide}:sigma_px=2"
    lights = [key, Light("rim", rim.painting, rim.weight, chain=chain)]
    plan = plan_for(light_inputs(base, lights, RenderOptions()), RenderOptions(weights="clamp"))  # no normalising
    got = FrameStages(plan).stages(1)["weights_filtered"][1]
    # The same chain on the rim's weight in a three-input render of T0, the key's painting and W.
    three = plan_for(
        three_inputs(base, key.painting, rim.weight, RenderOptions(chain=chain)), RenderOptions(chain=chain)
    )
    want = FrameStages(three).stages(1)["w_filtered"]
    np.testing.assert_array_equal(got, want)
    # ... and not the unfiltered weight.
    assert not np.array_equal(got, np.clip(values(rim.weight, 1), 0, 1).astype(np.float32))


def test_light_groups_of_one_multilayer_weight_render(tmp_path):
    """Blender's light groups: one W file with a layer per light, each light reading its own."""
    from bary_comp.pipeline.light_groups import light_group_lights

    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1, 2))
    rng = np.random.default_rng(3)
    layered = {f: rng.uniform(0, 1, (12, 16, 6)).astype(np.float32) for f in (1, 2)}
    names = [f"ViewLayer.Combined_{n}.{c}" for n in ("key", "rim") for c in "RGB"]
    for f, pixels in layered.items():
        write_exr(tmp_path / "W" / f"w.{f:04d}.exr", pixels, channels=names, pixel_type="float")
    lights = light_group_lights(str(tmp_path / "W"), "Combined_*", str(tmp_path / "T1_{light}"))
    assert [(x.name, x.weight_layer) for x in lights] == [
        ("key", "ViewLayer.Combined_key"),
        ("rim", "ViewLayer.Combined_rim"),
    ]
    render(light_inputs(base, lights, RenderOptions()), tmp_path / "o" / "c.####.exr")
    for f in (1, 2):
        weights = [
            stored(tmp_path / "W" / f"w.{f:04d}.exr", names[:3]),
            stored(tmp_path / "W" / f"w.{f:04d}.exr", names[3:]),
        ]
        want = lights_reference(
            values(base, f), [values(key.painting, f), values(rim.painting, f)], weights, "normalize"
        )
        np.testing.assert_allclose(stored(tmp_path / "o" / f"c.{f:04d}.exr"), want, rtol=1e-5, atol=1e-5)
