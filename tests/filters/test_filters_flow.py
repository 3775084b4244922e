"""The optical flow of a pair of frames depends on that pair alone: not on the flows computed
before it in the same thread (OpenCV's DIS object keeps state from its last call), so a frame's
flow is the same whichever worker thread renders it and in whatever order."""

import numpy as np

from bary_comp.filters._flow import flow_field
from bary_comp.filters.base import FrameContext


def test_a_pairs_flow_does_not_depend_on_the_flows_before_it():
    rng = np.random.default_rng(11)
    frames = [rng.uniform(-0.05, 1.05, (53, 37, 3)).astype(np.float32) for _ in range(4)]
    ctx = FrameContext()
    first = flow_field(frames[1], frames[0], ctx)
    for a, b in ((2, 1), (3, 2), (0, 3), (2, 0)):
        flow_field(frames[a], frames[b], ctx)
    again = flow_field(frames[1], frames[0], ctx)
    assert first is not None and np.abs(first).max() > 0.0
    np.testing.assert_array_equal(again, first)
