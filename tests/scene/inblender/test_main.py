"""main.py as bary-comp starts it (its own process, the real command lines): describe's digests,
a render's result, files and progress events, exit codes, and a Blender killed mid-pass."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.scene.inblender import cases
from tests.scene.inblender.conftest import MAIN, environment

EVENT = "@bary-comp "


def events(stdout: str) -> list[dict]:
    return [json.loads(line[len(EVENT) :]) for line in stdout.splitlines() if line.startswith(EVENT)]


def test_geometry_digests_follow_what_moves_and_lighting_digests_the_lights(rendered):
    base, again, relit, moved, sticky = (
        rendered.result("digests", n) for n in ("lights", "again", "relit", "moved", "sticky")
    )
    for result in (base, again, relit, moved, sticky):
        assert result["ok"], result
    assert again["digests"] == base["digests"]  # the same file gives the same digests
    geometry, lighting = base["digests"]["geometry"], base["digests"]["lighting"]
    assert relit["digests"]["geometry"] == geometry and relit["digests"]["lighting"] != lighting
    assert moved["digests"]["lighting"] == lighting and moved["digests"]["geometry"] != geometry
    assert geometry["1"] == geometry["2"]  # nothing in the lights scene moves
    assert sticky["digests"]["geometry"]["1"] != sticky["digests"]["geometry"]["2"]  # the card moves
    assert base["lights"] == [{"name": "fill lamp", "type": "POINT"}, {"name": "key", "type": "SUN"}]
    assert base["world_emits"] is True and sticky["world_emits"] is False
    floor = next(o for o in base["objects"] if o["name"] == "Floor")
    assert floor == {"name": "Floor", "type": "MESH", "properties": {"bary_reflection": 0.3}}
    assert base["features"]["light_groups"] is True
    assert base["blender"].startswith(rendered.blender.name)


def test_a_still_scene_has_one_geometry_digest_on_every_frame(rendered):
    result = rendered.result("digests", "still")
    assert result["ok"], result
    assert len(set(result["digests"]["geometry"].values())) == 1


def _render_request(rendered, folder, frames, samples=4, passes=None) -> dict:
    painting = rendered.root / "paintings" / "sticky.exr"
    return {
        "protocol": 1,
        "action": "render",
        "scene": str(rendered.root / "scenes" / "sticky.blend"),
        "frames": frames,
        "render": {"samples": samples, "threads": 2},
        "paintings": {"T0": {"path": str(painting), "colourspace": "Linear"}},
        "passes": passes or [{"name": "T0", "kind": "painting", "painting": "T0"}, {"name": "W", "kind": "weight"}],
        "output": {"dir": str(folder / "out")},
    }


def _start(rendered, folder, request) -> tuple[list[str], str]:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "request.json").write_text(json.dumps(request), encoding="utf-8")
    result = str(folder / "result.json")
    return rendered.blender.command(MAIN, "--request", str(folder / "request.json"), "--result", result), result


def test_a_render_writes_its_frames_with_events(rendered, tmp_path):
    command, result_path = _start(rendered, tmp_path, _render_request(rendered, tmp_path, [2, 1]))
    proc = subprocess.run(command, capture_output=True, text=True, timeout=240, env=environment())
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    result = json.loads(Path(result_path).read_text(encoding="utf-8"))
    assert result == {"protocol": 1, "ok": True, "blender": result["blender"], "written": {"W": [2, 1], "T0": [2, 1]}}
    seen = events(proc.stdout)
    assert [(e["event"], e["pass"], e.get("frame")) for e in seen] == [
        ("pass", "W", None),
        ("frame", "W", 2),
        ("frame", "W", 1),
        ("pass", "T0", None),
        ("frame", "T0", 2),
        ("frame", "T0", 1),
    ]
    assert all(e["frames"] == 2 for e in seen if e["event"] == "pass")
    assert all(e["seconds"] > 0 for e in seen if e["event"] == "frame")
    files = sorted(p.relative_to(tmp_path / "out").as_posix() for p in (tmp_path / "out").rglob("*") if p.is_file())
    assert files == ["T0/T0.0001.exr", "T0/T0.0002.exr", "W/W.0001.exr", "W/W.0002.exr"]  # no temporary left
    assert cases.read_exr(tmp_path / "out" / "W" / "W.0001.exr").shape == (64, 64, 3)


def test_bad_input_exits_2_through_the_command_line(rendered, tmp_path):
    request = _render_request(rendered, tmp_path, [1])
    request["camera"] = "Nope"
    command, result_path = _start(rendered, tmp_path, request)
    proc = subprocess.run(command, capture_output=True, text=True, timeout=240, env=environment())
    assert proc.returncode == 2, proc.stdout[-2000:] + proc.stderr[-2000:]
    result = json.loads(Path(result_path).read_text(encoding="utf-8"))
    assert result["ok"] is False and result["object"] == "Nope" and "Traceback" not in proc.stderr


def test_a_request_that_is_no_json_is_exit_2(rendered, tmp_path):
    (tmp_path / "request.json").write_text("{not json", encoding="utf-8")
    command = rendered.blender.command(
        MAIN, "--request", str(tmp_path / "request.json"), "--result", str(tmp_path / "r.json")
    )
    proc = subprocess.run(command, capture_output=True, text=True, timeout=240, env=environment())
    assert proc.returncode == 2
    assert "cannot read the request" in json.loads((tmp_path / "r.json").read_text())["error"]


@pytest.mark.slow
def test_a_blender_killed_mid_pass_leaves_no_half_written_frame(rendered, tmp_path):
    """Killed while rendering, the frames renamed into place are whole EXRs and each had its
    event; the frame being written has its temporary name only."""
    frames = list(range(1, 41))
    request = _render_request(
        rendered, tmp_path, frames, samples=512, passes=[{"name": "T0", "kind": "painting", "painting": "T0"}]
    )
    command, _ = _start(rendered, tmp_path, request)
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=environment())
    done = []
    try:
        assert proc.stdout is not None
        for line in proc.stdout:
            if line.startswith(EVENT) and json.loads(line[len(EVENT) :])["event"] == "frame":
                done.append(json.loads(line[len(EVENT) :])["frame"])
                if len(done) == 2:
                    time.sleep(0.05)  # into the next frame's render
                    os.kill(proc.pid, signal.SIGKILL)
                    break
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
        if proc.stdout is not None:
            proc.stdout.close()
    assert proc.returncode == -signal.SIGKILL
    folder = tmp_path / "out" / "T0"
    finals = sorted(int(p.name.split(".")[1]) for p in folder.glob("T0.*.exr"))
    assert finals[: len(done)] == done and len(finals) <= len(done) + 1, (finals, done)
    for frame in finals:
        assert cases.read_exr(folder / f"T0.{frame:04d}.exr").shape == (64, 64, 3)
    assert len(finals) < len(frames)
