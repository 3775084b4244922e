"""The W stage on its own: chains in order, temporal windows clipped at the ends of the whole
timeline, each intermediate frame computed once, a chunk the same as a full run."""

from collections import Counter
from types import SimpleNamespace

import numpy as np

from bary_comp.pipeline.wstage import WStage

TIMELINE = (1001, 1002, 1003, 1004, 1005)


class Double:
    """A spatial filter: 2 * W."""

    radius_frames = 0

    def __call__(self, w, ctx):
        return w * np.float32(2)


class WindowMean:
    """A temporal filter of radius 1: the mean of the neighbours it is given."""

    radius_frames = 1

    def __init__(self):
        self.offsets = {}

    def __call__(self, w, ctx):
        self.offsets[ctx.frame] = sorted(ctx.neighbours)
        return np.mean([ctx.neighbours[k] for k in sorted(ctx.neighbours)], axis=0)


def _stage(chain):
    loads = Counter()

    def load_w(frame):
        loads[frame] += 1
        return np.full((2, 3, 1), frame - 1000, np.float32)

    def context(frame, guides, neighbours, neighbour_guides=None):
        return SimpleNamespace(frame=frame, neighbours=neighbours)

    return WStage(chain, TIMELINE, load_w, context, lambda frame: {}), loads


def _expected(frame):
    """numpy on the raw values 1..5: double, mean over the clipped window, double."""
    i = TIMELINE.index(frame)
    window = [2.0 * (f - 1000) for f in TIMELINE[max(0, i - 1) : i + 2]]
    return 2.0 * np.mean(window)


def test_spatial_filters_run_in_order_on_the_raw_w():
    stage, loads = _stage([Double(), Double()])
    assert np.all(stage(1003) == 12) and loads == {1003: 1}
    given = np.full((2, 3, 1), 0.5, np.float32)
    assert np.all(stage(1004, w=given) == 2) and loads == {1003: 1}  # the caller's W: nothing loaded


def test_temporal_windows_stop_at_the_ends_of_the_timeline():
    mean = WindowMean()
    stage, loads = _stage([Double(), mean, Double()])
    for frame in TIMELINE:
        np.testing.assert_allclose(stage(frame), _expected(frame), rtol=0, atol=1e-6)
    assert mean.offsets == {1001: [0, 1], 1002: [-1, 0, 1], 1003: [-1, 0, 1], 1004: [-1, 0, 1], 1005: [-1, 0]}
    assert loads == {f: 1 for f in TIMELINE}  # each neighbour's filtered W is computed once
    assert stage.radius == 1


def test_a_chunk_renders_as_in_the_full_run():
    stage, _ = _stage([Double(), WindowMean(), Double()])
    chunk = [stage(f) for f in (1004, 1005)]
    full_stage, _ = _stage([Double(), WindowMean(), Double()])
    full = {f: full_stage(f) for f in TIMELINE}
    assert all(np.array_equal(c, full[f]) for c, f in zip(chunk, (1004, 1005)))


def test_release_before_forgets_frames_no_later_frame_needs():
    stage, loads = _stage([WindowMean()])
    for frame in (1001, 1002, 1003):
        stage(frame)
    stage.release_before(1004)  # frames before 1003 are outside every later window
    stage(1003)
    assert loads[1002] == 2 and loads[1003] == 1 and loads[1004] == 1
