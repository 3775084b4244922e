"""The missing-frame policy frame by frame, against numpy on the stored values (mutants of
bary_comp/pipeline/plan.py's frame mapping that survived the rest of the suite: docs/testing.md)."""

import os

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from tests.imagefiles import read_file, write_sequence

FRAMES = range(1, 8)


@pytest.fixture
def gappy(tmp_path):
    """Float EXR sequences 1-7: T1 (RGBA) lacks 3 and 4 (a gap of two), W lacks 6; every frame
    differs."""
    rng = np.random.default_rng(21)
    data = {
        k: {f: rng.random((4, 6, 4 if k == "T1" else 3), dtype=np.float32) * 2 for f in FRAMES}
        for k in ("T0", "T1", "W")
    }
    for label, frames in data.items():
        write_sequence(
            tmp_path / label, label.lower(), frames, ext="exr", channels=["R", "G", "B", "A"] if label == "T1" else None
        )
    for label, frame in (("T1", 3), ("T1", 4), ("W", 6)):
        os.remove(tmp_path / label / f"{label.lower()}.{frame:04d}.exr")
    return tmp_path, data


@pytest.mark.parametrize("policy", ["hold", "black"])
def test_each_frame_takes_the_policys_source_frame(gappy, policy):
    root, data = gappy
    result = CliRunner().invoke(
        render_app,
        [str(root / k) for k in ("T0", "T1", "W")]
        + ["-o", str(root / "o" / "c.####.exr"), "--exr-type", "float", "--missing", policy, "-q"],
    )
    assert result.exit_code == 0, result.output
    held = {"T1": {3: 2, 4: 2}, "W": {6: 5}}  # the last frame on disk before each gap
    for frame in FRAMES:
        inputs = {}
        for label, frames in data.items():
            gap = held.get(label, {}).get(frame)
            if gap is None:
                inputs[label] = frames[frame].astype(np.float64)
            else:
                inputs[label] = (
                    frames[gap].astype(np.float64) if policy == "hold" else np.zeros_like(frames[gap], float)
                )
        w = np.clip(inputs["W"], 0, 1)
        t0, t1 = inputs["T0"], inputs["T1"]
        got = read_file(root / "o" / f"c.{frame:04d}.exr")
        np.testing.assert_allclose(
            got[..., :3], t0 + w * (t1[..., :3] - t0), rtol=0, atol=1e-5, err_msg=f"frame {frame}"
        )
        # T0 has no alpha (1); a black T1 frame has alpha 0.
        np.testing.assert_allclose(got[..., 3], 1 + w.mean(axis=2) * (t1[..., 3] - 1), rtol=0, atol=1e-5)


def test_frames_outside_an_inputs_range_are_refused_whatever_the_policy(gappy):
    root, _ = gappy
    os.remove(root / "W" / "w.0007.exr")  # W now ends at 5: frame 7 lies outside it, not in a gap
    result = CliRunner().invoke(
        render_app,
        [str(root / k) for k in ("T0", "T1", "W")] + ["-o", str(root / "o" / "c.####.exr"), "--missing", "hold"],
    )
    assert result.exit_code == 2
    assert "W lacks frames 6-7" in result.output
    assert not (root / "o").exists()


def test_frames_declared_in_a_pattern_are_rendered_or_reported(gappy):
    root, _ = gappy
    # T0 names frames 1-9; only 1-7 exist: 8 and 9 belong to the render, and T0 lacks them.
    result = CliRunner().invoke(
        render_app,
        [
            str(root / "T0" / "t0.1-9####.exr"),
            str(root / "T1"),
            str(root / "W"),
            "-o",
            str(root / "o" / "c.####.exr"),
            "--missing",
            "hold",
        ],
    )
    assert result.exit_code == 2
    assert "T0 lacks frames 8-9" in result.output


def test_requested_frames_past_the_sequences_with_a_temporal_filter_are_reported(gappy):
    root, _ = gappy
    result = CliRunner().invoke(
        render_app,
        [str(root / k) for k in ("T0", "T1", "W")]
        + [
            "-o",
            str(root / "o" / "c.####.exr"),
            "--missing",
            "hold",
            "--frames",
            "6-9",
            "-w",
            "temporal=radius_frames=1",
        ],
    )
    assert result.exit_code == 2, result.output
    assert "T0 lacks frames 8-9" in result.output


def test_a_declared_range_with_no_file_on_disk_is_reported(gappy):
    root, _ = gappy
    result = CliRunner().invoke(
        render_app,
        [
            str(root / "T0" / "t0.20-25####.exr"),
            str(root / "T1"),
            str(root / "W"),
            "-o",
            str(root / "o" / "c.####.exr"),
        ],
    )
    assert result.exit_code == 2, result.output
    assert "no frames of" in result.output and "exist on disk" in result.output
    assert "Traceback" not in result.output
