"""The plan in two parts: the inputs part alone for tools that write no render, the whole plan
(inputs part + output plan) for a render."""

from dataclasses import fields

import pytest

from bary_comp.errors import UsageError
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import InputsPlan, make_plan, plan_inputs
from bary_comp.pipeline.runner import FrameRenderer, FrameStages


def test_a_render_plan_is_the_inputs_part_plus_an_output(seqs):
    tmp, _ = seqs
    ins = [str(tmp / k) for k in ("T0", "T1", "W")]
    options = RenderOptions(frames="1002-1003", chain="invert")
    part = plan_inputs(*ins, options)
    whole = make_plan(*ins, str(tmp / "out" / "c.####.exr"), options)
    assert isinstance(whole, InputsPlan) and not hasattr(part, "output")
    for f in fields(InputsPlan):
        if f.name not in ("inputs", "config", "chain", "working"):
            assert getattr(part, f.name) == getattr(whole, f.name), f.name
    assert part.frames == (1002, 1003) and str(part.chain) == str(whole.chain) == "invert"
    assert whole.output.path(1002) == str(tmp / "out" / "c.1002.exr")


def test_the_inputs_part_needs_no_output_to_be_valid(seqs):
    """An output the render would refuse (inside an input folder) does not stop the inputs part."""
    tmp, _ = seqs
    ins = [str(tmp / k) for k in ("T0", "T1", "W")]
    with pytest.raises(UsageError, match="inside the input directory"):
        make_plan(*ins, str(tmp / "T0" / "c.####.png"))
    stages = FrameStages(plan_inputs(*ins)).stages(1001)
    assert stages["composite"].shape == (12, 16, 3)
    assert issubclass(FrameRenderer, FrameStages)
