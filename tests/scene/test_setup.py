"""``bary-comp scene --setup``: the bpy wheel's environment, made once, pip's options passed on.

pip and venv are stood in for here (the real environment is made by CI, through the same code,
in tests/scene/conftest.py's ``bpy_python``)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from bary_comp.errors import RenderError
from bary_comp.scene import setup as setup_code
from bary_comp.scene.setup import READY, REQUIREMENTS, env_dir, env_python, is_ready
from bary_comp.scene.setup import setup as make_environment

pytestmark = pytest.mark.usefixtures("private_cache")


@pytest.fixture
def stand_ins(monkeypatch):
    """venv makes a folder with a python; pip records its command; the check prints a version."""
    commands: list[list[str]] = []

    def run(command, report, what):
        commands.append(list(command))
        if command[1:3] == ["-m", "venv"]:
            python = env_python(Path(command[3]))
            python.parent.mkdir(parents=True)
            python.write_text("#!/bin/sh\n")
        report(f"ran {what}")

    def check(command, **kw):
        return subprocess.CompletedProcess(command, 0, stdout="5.0.1\n", stderr="")

    monkeypatch.setattr(setup_code, "_run", run)
    monkeypatch.setattr(setup_code.subprocess, "run", check)
    return commands


def test_the_environment_is_in_the_user_cache_folder(private_cache):
    assert env_dir() == private_cache / "bary-comp" / "blender-5.0.1"


def test_setup_installs_once_with_pips_options(stand_ins):
    lines: list[str] = []
    python, version = make_environment(["--find-links=/wheels", "--no-index"], report=lines.append)
    assert (python, version) == (env_python(env_dir()), "5.0.1") and is_ready(env_dir())
    venv, pip = stand_ins
    assert venv[1:] == ["-m", "venv", str(env_dir())]
    assert pip[:4] == [str(python), "-m", "pip", "install"]
    assert pip[-4:] == ["--find-links=/wheels", "--no-index", *REQUIREMENTS] and REQUIREMENTS == (
        "bpy==5.0.1",
        "numpy<2",
    )
    assert lines[-1] == f"ready: Blender 5.0.1 in {env_dir()}"
    stand_ins.clear()
    make_environment(report=lines.append)  # again: nothing to do
    assert stand_ins == [] and lines[-1].startswith("ready: Blender 5.0.1")


def test_an_unfinished_environment_is_made_again(stand_ins):
    env_dir().mkdir(parents=True)
    (env_dir() / "half-installed").write_text("")
    make_environment()
    assert not (env_dir() / "half-installed").exists() and (env_dir() / READY).read_text() == "5.0.1\n"


def test_a_failing_pip_is_an_error_and_leaves_nothing_ready(monkeypatch, private_cache):
    monkeypatch.setattr(setup_code, "_base_python", lambda: sys.executable)
    pip_fails = [sys.executable, "-c", "import sys; print('no matching distribution'); sys.exit(1)"]
    with pytest.raises(RenderError, match="no matching distribution"):
        setup_code._run(pip_fails, lambda line: None, "pip install")
    assert not is_ready(env_dir())
