"""Anchors of the temporal filter: composites of a 5-frame sequence rendered through the CLI,
equal to numpy's weighted mean or median over the documented window (cut and renormalised at
the ends of the sequence), then the blend; also when only part of the sequence is rendered."""

import numpy as np
import pytest

from . import references as ref
from .anchors import assert_composite, random_inputs, render, smooth_weights, write_inputs

FRAMES = (1, 2, 3, 4, 5)

CASES = [
    ("temporal", dict(radius=2)),
    ("temporal=radius_frames=1:kind=box", dict(radius=1, kind="box")),
    ("temporal=radius_frames=2:kind=median", dict(radius=2, kind="median")),
    ("temporal=radius_frames=3:sigma_frames=1.5", dict(radius=3, sigma_frames=1.5)),
]


@pytest.mark.parametrize("chain,kw", CASES, ids=[c for c, _ in CASES])
def test_temporal_composite(tmp_path, chain, kw):
    stored = random_inputs(tmp_path, np.random.default_rng(1651), frames=FRAMES)
    got = render(tmp_path, "-w", chain)
    for frame in FRAMES:
        assert_composite(got, stored, frame, ref.temporal(stored["W"], frame, **kw))


@pytest.mark.cpu_levels
def test_a_chunk_uses_the_whole_sequence_as_neighbours(tmp_path):
    stored = random_inputs(tmp_path, np.random.default_rng(1652), frames=FRAMES)
    got = render(tmp_path, "-w", "temporal=radius_frames=2:kind=box", "--frames", "4-5")
    assert sorted(got) == [4, 5]
    for frame in (4, 5):
        assert_composite(got, stored, frame, ref.temporal(stored["W"], frame, 2, "box"))


def test_neighbours_are_filtered_by_the_filters_before(tmp_path):
    stored = random_inputs(tmp_path, np.random.default_rng(1653), frames=FRAMES)
    got = render(tmp_path, "-w", "gamma=gamma=2,temporal=radius_frames=1,invert")
    gammaed = {f: ref.srgb_decode(ref.gamma(ref.srgb_encode(w), 2.0)) for f, w in stored["W"].items()}
    for frame in FRAMES:
        assert_composite(got, stored, frame, 1.0 - ref.temporal(gammaed, frame, 1))


def test_motion_compensated_mean_of_flat_frames(tmp_path):
    # Whatever flow is found, warping a flat frame leaves it flat: the output is the plain
    # Gaussian mean of the frames' values.
    rng = np.random.default_rng(1654)
    h, w = 24, 32
    t0 = {f: (rng.random((h, w, 3)) * 0.7).astype(np.float32) for f in FRAMES}
    t1 = {f: (0.8 + rng.random((h, w, 3)) * 0.7).astype(np.float32) for f in FRAMES}
    flat = {f: np.tile(rng.random(3) * 0.9 + 0.05, (h, w, 1)).astype(np.float32) for f in FRAMES}
    stored = write_inputs(tmp_path, t0, t1, flat)
    got = render(tmp_path, "-w", "temporal=radius_frames=2:motion=flow")
    for frame in FRAMES:
        assert_composite(got, stored, frame, ref.temporal(stored["W"], frame, 2))


def test_motion_compensation_follows_a_moving_pattern(tmp_path):
    # W translates by 2 px a frame. Perfect compensation gives back the current frame; the
    # plain mean (numpy's reference of motion=none) ghosts. DIS flow is not reproduced here:
    # the law is that it lands far nearer the first than the second, away from the borders.
    rng = np.random.default_rng(1655)
    h, w = 48, 64
    pattern = smooth_weights(rng, h, w + 2 * len(FRAMES), lo=0.1, hi=0.9)
    t0 = {f: np.zeros((h, w, 3), np.float32) for f in FRAMES}
    t1 = {f: np.ones((h, w, 3), np.float32) for f in FRAMES}
    moving = {f: np.ascontiguousarray(pattern[:, 2 * f : 2 * f + w]) for f in FRAMES}
    stored = write_inputs(tmp_path, t0, t1, moving)
    got = render(tmp_path, "-w", "temporal=radius_frames=2:motion=flow")
    inner = (slice(8, -8), slice(8, -8))
    frame = 3
    compensated = np.abs(got[frame] - stored["W"][frame])[inner].mean()  # T0 = 0, T1 = 1: C = W
    ghosted = np.abs(ref.temporal(stored["W"], frame, 2) - stored["W"][frame])[inner].mean()
    assert compensated < 0.05 * ghosted, (compensated, ghosted)
