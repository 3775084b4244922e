"""render(), the Python API, for every form of inputs: three paths, a base and lights, a ramp."""

from __future__ import annotations

import numpy as np
import pytest

import bary_comp
from bary_comp.errors import UsageError
from bary_comp.pipeline.entry import render
from bary_comp.pipeline.inputs import Light, Ramp, light_inputs, ramp_inputs
from bary_comp.pipeline.options import RenderOptions
from tests.exrfiles import stored
from tests.pipeline.lights_refs import (
    lights_reference,
    ramp_reference,
    values,
    write_inputs,
)


def test_light_is_exported_with_render():
    assert bary_comp.Light is Light and bary_comp.render is render and "Light" in bary_comp.__all__


def test_render_with_lights_and_a_policy(tmp_path):
    base, lights = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    key, rim = lights
    lit = [Light("key", key.painting, key.weight, chain="invert"), rim]
    summary = render(
        output=str(tmp_path / "o" / "c.####.exr"), base=base, lights=lit, weights="clamp", exr_type="float"
    )
    assert summary.frames_rendered == 1 and summary.chain == "W:key: invert"
    weights = [1.0 - np.clip(values(key.weight, 1), 0, 1), values(rim.weight, 1)]
    want = lights_reference(values(base, 1), [values(key.painting, 1), values(rim.painting, 1)], weights, "clamp")
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.0001.exr"), want, rtol=1e-5, atol=1e-5)


def test_render_a_ramp_with_even_knots_by_default(tmp_path):
    base, (a, b) = write_inputs(tmp_path, ["a", "b"], frames=(1,))
    paths = [base, a.painting, b.painting]
    render(output=str(tmp_path / "o" / "c.####.exr"), ramp=paths, w=a.weight, exr_type="float")
    want = ramp_reference([values(p, 1) for p in paths], values(a.weight, 1), (0.0, 0.5, 1.0))
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.0001.exr"), want, rtol=1e-5, atol=1e-6)
    render(output=str(tmp_path / "k" / "c.####.exr"), ramp=paths, w=a.weight, knots=(0, 0.2, 1), exr_type="float")
    want = ramp_reference([values(p, 1) for p in paths], values(a.weight, 1), (0.0, 0.2, 1.0))
    np.testing.assert_allclose(stored(tmp_path / "k" / "c.0001.exr"), want, rtol=1e-5, atol=1e-6)


def test_render_takes_inputs_as_built(tmp_path):
    base, lights = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    render(output=str(tmp_path / "a" / "c.####.exr"), base=base, lights=lights)
    render(output=str(tmp_path / "b" / "c.####.exr"), inputs=light_inputs(base, lights, RenderOptions()))
    assert (tmp_path / "a" / "c.0001.exr").read_bytes() == (tmp_path / "b" / "c.0001.exr").read_bytes()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(base="T0/"), "render() got base: give t0, t1 and w; or base and lights"),
        (dict(t0="T0/", t1="T1/"), "render() got t0, t1:"),
        (dict(t0="T0/", t1="T1/", w="W/", lights=[]), "render() got lights, t0, t1, w:"),
        (dict(t0="T0/", t1="T1/", w="W/", knots=(0, 1)), "render() got knots, t0, t1, w:"),
        (dict(base="T0/", lights=[Light("a", "T1/", "W/")], chain="invert"), "give each Light its own chain"),
        (dict(ramp=[], w="W/"), "a ramp needs two or more paintings, got none"),
        (
            dict(inputs=ramp_inputs(["P0/", "P1/"], "W/", Ramp((0, 1)), RenderOptions()), w="W/"),
            "render() got inputs, w:",
        ),
        ({}, "render() got no inputs"),
    ],
)
def test_a_mix_of_forms_is_a_usage_error(tmp_path, kwargs, message):
    with pytest.raises(UsageError) as caught:
        render(output=str(tmp_path / "o.exr"), **kwargs)
    assert message in str(caught.value) and caught.value.exit_code == 2
    assert not (tmp_path / "o.exr").exists()


def test_an_output_is_needed():
    with pytest.raises(UsageError, match="needs an output"):
        render(base="T0/", lights=[])
