"""Finding Blender, the command lines it is started with, and reading its events."""

from __future__ import annotations

import stat

import pytest

from bary_comp.errors import BlenderNotFound
from bary_comp.scene import blender as blender_module
from bary_comp.scene.blender import MAIN, Blender, Tracker, child_environment, find_blender, parse_event
from bary_comp.scene.setup import READY, env_dir, env_python

pytestmark = pytest.mark.usefixtures("private_cache")


def executable(path):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("#!/bin/sh\n", encoding="utf-8")
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return path


def test_events_are_found_among_blenders_own_output():
    assert parse_event('@bary-comp {"event": "frame", "pass": "W", "frame": 3, "seconds": 1.2}\n') == {
        "event": "frame",
        "pass": "W",
        "frame": 3,
        "seconds": 1.2,
    }
    # Blender's own half line before it, a trailing one after
    assert parse_event('Fra:3 Mem:1M @bary-comp {"event": "pass", "pass": "T0", "frames": 2} tail')["pass"] == "T0"
    for line in ("Fra:1 Mem:12.00M | Rendering", "@bary-comp {broken", '@bary-comp ["event"]', '@bary-comp {"x": 1}'):
        assert parse_event(line) is None


def test_the_tracker_names_the_pass_and_frame_blender_is_on():
    t = Tracker({"W": [4, 5, 6]})
    assert t.where() == "while loading the scene"
    t.see({"event": "pass", "pass": "W", "frames": 3})
    assert t.where() == "while rendering pass W frame 4"
    t.see({"event": "frame", "pass": "W", "frame": 4})
    assert t.where() == "while rendering pass W frame 5"
    # the passes of one render (light groups) are announced together and finish frames together
    t = Tracker({"W": [1, 2], "W_key": [1, 2], "W_world": [1, 2]})
    for name in ("W", "W_key", "W_world"):
        t.see({"event": "pass", "pass": name, "frames": 2})
    for name in ("W", "W_key", "W_world"):
        t.see({"event": "frame", "pass": name, "frame": 1})
    assert t.where() == "while rendering pass W frame 2"
    t = Tracker.of({"frames": [1, 2], "passes": [{"name": "T0", "frames": [1]}, {"name": "T1", "frames": [1]}]})
    t.see({"event": "pass", "pass": "T0", "frames": 1})
    t.see({"event": "frame", "pass": "T0", "frame": 1})
    t.see({"event": "pass", "pass": "T1", "frames": 1})
    assert t.where() == "while rendering pass T1 frame 1"
    t.see({"event": "frame", "pass": "T1", "frame": 1})
    assert t.where() == "after its last frame"


def test_the_two_ways_of_starting_blender():
    wheel = Blender("/venv/bin/python", wheel=True).command("r.json", "s.json")
    assert wheel == ["/venv/bin/python", str(MAIN), "--request", "r.json", "--result", "s.json"]
    exe = Blender("/usr/bin/blender", wheel=False).command("r.json", "s.json")
    assert exe == [
        "/usr/bin/blender",
        "--background",
        "--factory-startup",
        "--python-exit-code",
        "3",
        "--python",
        str(MAIN),
        "--",
        "--request",
        "r.json",
        "--result",
        "s.json",
    ]


def test_blender_is_looked_for_in_order(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))
    with pytest.raises(BlenderNotFound, match="no Blender found: run `bary-comp scene --setup`") as info:
        find_blender()
    assert info.value.exit_code == 2 and "apt-get install blender" in str(info.value)
    on_path = executable(tmp_path / "bin" / "blender")
    assert find_blender() == Blender(str(on_path), wheel=False)
    python = executable(env_python(env_dir()))
    assert find_blender() == Blender(str(on_path), wheel=False)  # not ready: no marker yet
    (env_dir() / READY).write_text("5.0.1\n")
    assert find_blender() == Blender(str(python), wheel=True)  # --setup's environment first
    other = executable(tmp_path / "other" / "blender")
    assert find_blender(blender=str(other)) == Blender(str(other), wheel=False)
    assert find_blender(blender_python=str(other)) == Blender(str(other), wheel=True)
    with pytest.raises(BlenderNotFound, match="--blender-python: .* does not exist"):
        find_blender(blender_python=str(tmp_path / "nope"))
    with pytest.raises(BlenderNotFound, match="not both"):
        find_blender(blender=str(other), blender_python=str(other))


def test_blender_gets_no_path_to_bary_comps_packages(monkeypatch):
    monkeypatch.setenv("PYTHONPATH", "/somewhere")
    monkeypatch.setenv("VIRTUAL_ENV", "/venv")
    monkeypatch.setenv("PIP_FIND_LINKS", "/wheels")
    env = child_environment()
    assert "PYTHONPATH" not in env and "VIRTUAL_ENV" not in env and env["PYTHONNOUSERSITE"] == "1"
    assert env["PIP_FIND_LINKS"] == "/wheels"


def test_a_blender_that_cannot_start_is_no_blender(tmp_path):
    broken = tmp_path / "blender"
    broken.write_text("not a program", encoding="utf-8")
    broken.chmod(broken.stat().st_mode | stat.S_IXUSR)
    with pytest.raises(BlenderNotFound, match="cannot start"):
        blender_module.run_script(Blender(str(broken), wheel=False), {"frames": []}, tmp_path / "work")
