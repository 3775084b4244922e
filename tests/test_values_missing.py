"""``--missing hold`` and ``--missing black``: every output frame checked against the frame it must
take, in gaps of one and of several frames, next to the first and the last frame, in several
inputs at once, in chunks of ``--frames`` that start inside a gap, on the banded and the
whole-frame routes, and in a video. Each input frame holds its own random picture, so a
composite made from any other frame fails.
"""

import os

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from tests.values_refs import blend, codes, read_back, render, srgb_decode, srgb_encode, write_png

SIZE = (6, 8)
FRAMES = tuple(range(1001, 1009))
LABELS = ("T0", "T1", "W")
# Gaps: T0 right after its first frame, T1 a run of three, W right before its last frame.
GAPS = {"T0": (1002,), "T1": (1004, 1005, 1006), "W": (1007,)}
HELD = {"T0": {1002: 1001}, "T1": {1004: 1003, 1005: 1003, 1006: 1003}, "W": {1007: 1006}}


def _sequences(root, gaps=GAPS):
    """8-bit PNG sequences with the gaps removed; returns each frame's decoded values."""
    values = {}
    for i, label in enumerate(LABELS):
        for f in FRAMES:
            samples = np.random.default_rng(100 * i + f).integers(0, 256, size=(*SIZE, 3)).astype(np.uint8)
            values[label, f] = srgb_decode(samples / 255.0)
            if f not in gaps.get(label, ()):
                write_png(root / label / f"x.{f}.png", samples, color_type=2)
    return values


def _expected(values, frame, policy="hold", held=HELD):
    def take(label):
        source = held[label].get(frame, frame) if policy == "hold" else frame
        if policy == "black" and frame in GAPS[label]:
            return np.zeros((*SIZE, 3))
        return values[label, source]

    return blend(take("T0"), take("T1"), take("W"))


def _render(root, output, *options):
    render(root / "T0", root / "T1", root / "W", "-o", output, "--exr-type", "float", *options)


@pytest.mark.parametrize("route", ["banded", "whole-frame"])
@pytest.mark.parametrize("policy", ["hold", "black"])
def test_every_frame_takes_the_right_source(tmp_path, policy, route):
    values = _sequences(tmp_path)
    filters = ["-w", "blur=sigma_px=0"] if route == "whole-frame" else []
    _render(tmp_path, tmp_path / "o" / "c.####.exr", "--missing", policy, *filters)
    for f in FRAMES:
        got = read_back(tmp_path / "o" / f"c.{f}.exr")
        np.testing.assert_allclose(got, _expected(values, f, policy), rtol=0, atol=2e-6, err_msg=f"frame {f}")


def test_held_frames_differ_from_their_neighbours(tmp_path):
    """The pictures tell the frames apart: a hold of the next or an earlier frame fails."""
    values = _sequences(tmp_path)
    for f in (1004, 1005, 1006):
        wrong = dict(HELD, T1={**HELD["T1"], f: f + 1 if f < 1006 else 1007})
        assert np.abs(_expected(values, f, held=wrong) - _expected(values, f)).max() > 0.05


@pytest.mark.parametrize(
    "chunks", [("1001-1003", "1004-1006", "1007-1008"), ("1005-1008", "1001-1004"), ("1002", "1006", "1007")]
)
def test_chunks_hold_frames_outside_the_chunk(tmp_path, chunks):
    """A chunk that starts inside a gap holds the frame before the gap, outside the chunk."""
    values = _sequences(tmp_path)
    wanted = set()
    for chunk in chunks:
        first, _, last = chunk.partition("-")
        wanted.update(range(int(first), int(last or first) + 1))
        _render(tmp_path, tmp_path / "o" / "c.####.exr", "--missing", "hold", "--frames", chunk, "--skip-existing")
    assert sorted(os.listdir(tmp_path / "o")) == [f"c.{f}.exr" for f in sorted(wanted)]
    for f in sorted(wanted):
        got = read_back(tmp_path / "o" / f"c.{f}.exr")
        np.testing.assert_allclose(got, _expected(values, f), rtol=0, atol=2e-6, err_msg=f"frame {f}")


def test_hold_with_one_worker_and_a_still(tmp_path):
    """A still T0 beside held frames, one frame at a time: the cache of shared frames gives
    each frame its own source."""
    values = _sequences(tmp_path, gaps={"T1": GAPS["T1"], "W": GAPS["W"]})
    still = tmp_path / "T0" / "x.1003.png"
    os.rename(still, tmp_path / "still.png")
    render(
        tmp_path / "still.png",
        tmp_path / "T1",
        tmp_path / "W",
        "-o",
        tmp_path / "o" / "c.####.exr",
        "--exr-type",
        "float",
        "--missing",
        "hold",
        "-j",
        "1",
    )
    for f in FRAMES:
        t1 = values["T1", HELD["T1"].get(f, f)]
        w = values["W", HELD["W"].get(f, f)]
        expected = blend(values["T0", 1003], t1, w)
        np.testing.assert_allclose(
            read_back(tmp_path / "o" / f"c.{f}.exr"), expected, rtol=0, atol=2e-6, err_msg=f"frame {f}"
        )


def test_held_frames_in_a_video(tmp_path):
    """FFV1 is lossless: each decoded frame, in order, is its own composite's codes."""
    import av

    values = _sequences(tmp_path)
    render(tmp_path / "T0", tmp_path / "T1", tmp_path / "W", "-o", tmp_path / "c.mkv", "--missing", "hold")
    with av.open(str(tmp_path / "c.mkv")) as container:
        decoded = [frame.to_ndarray(format="rgb24") for frame in container.decode(video=0)]
    assert len(decoded) == len(FRAMES)
    for got, f in zip(decoded, FRAMES):
        assert np.abs(got - codes(srgb_encode(_expected(values, f)), 8)).max() <= 1, f"frame {f}"


@pytest.mark.parametrize("lacking", [1001, 1008])
def test_hold_does_not_reach_past_the_ends(tmp_path, lacking):
    """Before a sequence's first frame or after its last there is nothing to hold: an error
    (exit 2) naming the input and the frame, and nothing written."""
    _sequences(tmp_path, gaps={"T1": (lacking,)})
    result = CliRunner().invoke(
        render_app,
        [
            str(tmp_path / "T0"),
            str(tmp_path / "T1"),
            str(tmp_path / "W"),
            "-o",
            str(tmp_path / "o" / "c.####.exr"),
            "--missing",
            "hold",
        ],
    )
    assert result.exit_code == 2, result.output
    assert f"T1 lacks frames {lacking}" in result.output
    assert not (tmp_path / "o").exists()
