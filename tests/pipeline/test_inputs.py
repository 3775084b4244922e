"""The typed inputs: each per-input option reaches its own input, in base, paintings, weights order."""

import pytest

from bary_comp.pipeline.inputs import Role, three_inputs
from bary_comp.pipeline.options import RenderOptions


def test_three_inputs_carry_their_own_options():
    options = RenderOptions(
        t0_layer="a",
        t1_layer="b",
        w_layer="c",
        t0_colorspace="ACEScg",
        t1_colorspace="Raw",
        w_colorspace="sRGB",
        chain="invert",
    )
    inputs = three_inputs("T0/", "T1/", "W/", options)
    assert [(s.label, s.path, s.role, s.layer, s.colorspace, s.chain) for s in inputs] == [
        ("T0", "T0/", Role.base, "a", "ACEScg", None),
        ("T1", "T1/", Role.painting, "b", "Raw", None),
        ("W", "W/", Role.weight, "c", "sRGB", "invert"),
    ]
    assert inputs.base.label == "T0" and [s.label for s in inputs.paintings] == ["T1"]
    assert [s.label for s in inputs.weights] == ["W"]


def test_lookup_by_label_and_the_option_that_names_a_colour_space():
    inputs = three_inputs("x", "y", "z", RenderOptions())
    assert inputs["T1"].path == "y" and inputs["W"].colorspace_option == "--w-colorspace"
    with pytest.raises(KeyError):
        inputs["T2"]
