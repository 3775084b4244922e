"""Blender killed mid-pass and bary-comp stopped by Ctrl-C: the error names the pass and frame, the
frames finished are kept, nothing half-written is presented, nothing keeps running."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.imagefiles import read_file

REPO = Path(__file__).resolve().parents[2]


def children_of(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            if int(stat.rpartition(")")[2].split()[1]) == pid:
                out.append(int(entry))
    return out


def start(args, tmp_path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO), "XDG_CACHE_HOME": str(tmp_path / "xdg")}
    return subprocess.Popen(
        [sys.executable, "-m", "bary_comp", "scene", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=tmp_path,
    )


def wait_for(path: Path, timeout_s: float = 60) -> None:
    end = time.monotonic() + timeout_s
    while not path.exists():
        if time.monotonic() > end:
            raise AssertionError(f"{path} never appeared")
        time.sleep(0.05)


def frames_kept(folder: Path) -> list[str]:
    """The frames in a pass folder, each read back whole (no half-written one under a final name)."""
    names = sorted(os.listdir(folder)) if folder.exists() else []
    for name in names:
        assert not name.startswith("."), name
        read_file(folder / name)
    return names


@pytest.fixture
def slow_shot(tmp_path, fake_blender, fake_scene, paintings):
    scene = fake_scene(geometry={str(f): f"g{f}" for f in range(1, 4)}, sleep=0.4)
    t0, t1 = paintings
    return [scene, "--t0-painting", t0, "--t1-painting", t1, "--blender-python", fake_blender.path]


def test_blender_killed_mid_pass(tmp_path, slow_shot):
    proc = start([*slow_shot, "--passes", tmp_path / "p", "-q"], tmp_path)
    wait_for(tmp_path / "p" / "W" / "W.0001.exr")
    (blender,) = children_of(proc.pid)
    os.kill(blender, signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert "Blender died while rendering pass W frame 2 (exit -9); the frames before it are kept" in err
    assert "Traceback" not in err
    assert frames_kept(tmp_path / "p" / "W") == ["W.0001.exr"]
    assert frames_kept(tmp_path / "p" / "T0") == [f"T0.000{f}.exr" for f in (1, 2, 3)]
    assert not (tmp_path / "p" / "shot.toml").exists()
    staging = tmp_path / "xdg" / "bary-comp" / "scene-cache" / "staging"
    assert [p for p in staging.rglob("*") if p.is_file()] == []  # its staging folder went with it


def test_ctrl_c_stops_blender_and_keeps_the_finished_frames(tmp_path, slow_shot):
    proc = start([*slow_shot, "--passes", tmp_path / "p", "-o", tmp_path / "c.####.exr"], tmp_path)
    wait_for(tmp_path / "p" / "W" / "W.0001.exr")
    (blender,) = children_of(proc.pid)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "stopping Blender; the frames it finished are kept" in err
    assert "stopped while rendering pass W frame 2" in err
    assert not Path(f"/proc/{blender}").exists() or "zombie" in Path(f"/proc/{blender}/status").read_text()
    assert frames_kept(tmp_path / "p" / "W") == ["W.0001.exr"]
    assert not list(tmp_path.glob("c.*.exr"))  # no composite of a part
    # the next run renders only what is missing
    again = start([*slow_shot, "--passes", tmp_path / "p", "-q", "--json"], tmp_path)
    out, err = again.communicate(timeout=120)
    assert again.returncode == 0, err
    import json

    assert json.loads(out)["scene"]["rendered"] == {"W": 2}
