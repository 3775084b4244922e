"""The medium, halftone and carried patterns through the pipeline: chunks and --resume give the
bytes of one run (Dask: test_distributed); a texture file that cannot be used stops the run
before frame one."""

from __future__ import annotations

import os

import numpy as np
import pytest

from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.pipeline.runner import run_plan
from tests.cli.test_cli import run as cli_run
from tests.filters import references
from tests.filters.test_filters_halftone import reference_threshold
from tests.imagefiles import read_file, write_file
from tests.pipeline.test_faults import make_inputs, reference_frame

#: Every new filter, each pattern filter carried by the flow (of W, or of T1 for grain) or boiling:
#: the window is bounded
#: (radius 2 + 3 + 2 + 2 = 9 frames) but reaches across the chunk boundary.
CHAIN = (
    "regions=regions=30,darken_edges,granulate=motion=flow:anchor_frames=3,"
    "halftone=motion=flow:anchor_frames=4:dots_per_100px=20,paper=motion=boil:boil_frames=2,"
    "grain=motion=flow:anchor_frames=3:flow_guide=t1,dither=method=blue-noise:motion=flow:anchor_frames=3:levels=4"
)
FRAMES = range(1001, 1011)


def render(inputs, out, frames=None, **kw):
    plan = make_plan(*inputs, str(out / "c.####.exr"), RenderOptions(frames=frames, chain=CHAIN, overwrite=True, **kw))
    return run_plan(plan)


def assert_same_bytes(a, b):
    names = sorted(os.listdir(a))
    assert names == sorted(os.listdir(b)) and len(names) == len(FRAMES)
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


@pytest.mark.cpu_levels
def test_chunks_and_resume_equal_one_run(tmp_path):
    inputs = make_inputs(tmp_path, frames=FRAMES, size=(40, 56))
    render(inputs, tmp_path / "full", jobs=2)
    render(inputs, tmp_path / "chunks", "1001-1004", jobs=1)
    render(inputs, tmp_path / "chunks", "1005-1010", jobs=1)
    assert_same_bytes(tmp_path / "full", tmp_path / "chunks")
    # A render stopped after some frames, then resumed.
    for f in (1003, 1004, 1008):
        (tmp_path / "chunks" / f"c.{f}.exr").unlink()
    plan = make_plan(*inputs, str(tmp_path / "chunks" / "c.####.exr"), RenderOptions(chain=CHAIN, skip_existing=True))
    assert run_plan(plan).frames_rendered == 3
    assert_same_bytes(tmp_path / "full", tmp_path / "chunks")


def test_a_halftone_render_equals_numpy(tmp_path):
    """The anchor: a rendered frame is numpy's screen of the stored W, blended in linear light."""
    inputs = make_inputs(tmp_path, frames=range(1, 4), size=(40, 56))
    chain = "halftone=shape=square:dots_per_100px=12.5:angles_deg=30.0:seed=2"
    plan = make_plan(*inputs, str(tmp_path / "o" / "c.####.exr"), RenderOptions(chain=chain, exr_type="float"))
    run_plan(plan)
    phase = np.random.default_rng([2, 0]).random(2)
    t = reference_threshold(40, 56, 8.0, 30.0, "square", phase)[:, :, None]

    def screen(w):
        v = np.clip(references.srgb_encode(w), 0, 1)
        return ((t < v) | (v >= 1)).astype(np.float64)

    want = reference_frame(tmp_path, 2, [screen])
    got = read_file(tmp_path / "o" / "c.0002.exr")
    assert np.mean(np.abs(got - want) > 1e-4) < 0.003  # pixels exactly on a threshold may flip


@pytest.mark.parametrize("size, why", [((200, 30), "up to the frame"), (None, "cannot be read")])
def test_a_texture_that_cannot_be_used_stops_before_frame_one(tmp_path, size, why):
    inputs = make_inputs(tmp_path, frames=range(1, 4), size=(40, 56))
    scan = tmp_path / "scan.png"
    if size is None:
        scan.write_bytes(b"\x89PNG broken")
    else:
        write_file(scan, np.zeros((size[1], size[0], 3), np.uint8))
    out = tmp_path / "o"
    result = cli_run(*inputs, "-o", out / "c.####.png", "-w", f"paper=texture={scan}")
    assert result.exit_code == 2, result.output
    assert "scan.png" in result.output and why in result.output
    assert "Traceback" not in result.output
    assert not out.exists() or not os.listdir(out)
