"""Fixtures of the scene stage's tests: a stand-in Blender, its scenes, paintings, and the two real
Blenders (skipped with the reason when one is missing, failed under CI)."""

from __future__ import annotations

import json
import os
import shutil
import stat
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.environment import unavailable
from tests.imagefiles import write_file

FAKE = Path(__file__).with_name("fakeblender.py")
#: A Python with bpy for development machines (CI makes its own with --setup's code).
BPY_PYTHON_ENV = "BARY_COMP_BPY_PYTHON"


@pytest.fixture
def private_cache(tmp_path, monkeypatch):
    """The user cache folder inside the test's folder: no test reads or fills the user's own."""
    home = tmp_path / "xdg-cache"
    home.mkdir()
    monkeypatch.setenv("XDG_CACHE_HOME", str(home))
    return home


@pytest.fixture
def fake_blender(tmp_path, monkeypatch):
    """A ``--blender-python`` that runs the stand-in; its log of rendered frames is ``.log``."""
    wrapper = tmp_path / "fake-python"
    wrapper.write_text(f'#!/bin/sh\nexec "{sys.executable}" "{FAKE}" "$@"\n', encoding="utf-8")
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)
    log = tmp_path / "rendered.log"
    monkeypatch.setenv("FAKE_BLENDER_LOG", str(log))

    class Fake:
        path = str(wrapper)

        @staticmethod
        def entries() -> list[dict]:
            """What it rendered: pass, frame and samples of each frame, in order."""
            return [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []

        @classmethod
        def rendered(cls) -> list[tuple[str, int]]:
            return [(e["pass"], e["frame"]) for e in cls.entries()]

        @staticmethod
        def clear() -> None:
            log.unlink(missing_ok=True)

    return Fake()


@pytest.fixture
def fake_scene(tmp_path):
    """``make(**fields)``: a stand-in scene file (``.blend``, JSON inside) of 3 frames at 8x4."""

    def make(name: str = "scene.blend", **fields) -> Path:
        scene = {"frame_start": 1, "frame_end": 3, "fps": 24.0, "resolution": [8, 4], **fields}
        path = tmp_path / name
        path.write_text(json.dumps(scene), encoding="utf-8")
        return path

    return make


@pytest.fixture
def paintings(tmp_path):
    """T0 and T1 paintings, 16x8 PNGs (the stand-in scene's aspect)."""
    rng = np.random.default_rng(21)
    t0 = write_file(tmp_path / "shadow.png", rng.integers(0, 256, (8, 16, 3)).astype(np.uint8))
    t1 = write_file(tmp_path / "lit.png", rng.integers(0, 256, (8, 16, 3)).astype(np.uint8))
    return t0, t1


@pytest.fixture(scope="session")
def blender_executable() -> str:
    """Blender as an executable (Debian's 3.4 in CI: .ci/install-blender)."""
    found = shutil.which("blender")
    if found is None:
        unavailable("no blender on PATH (apt-get install blender python3-numpy)")
    return found


@pytest.fixture(scope="session")
def bpy_python() -> str:
    """A Python with the bpy wheel: $BARY_COMP_BPY_PYTHON, else the environment bary-comp scene
    --setup made; under CI that environment is made here, by --setup's own code."""
    from bary_comp.scene.setup import env_dir, env_python, is_ready, setup

    given = os.environ.get(BPY_PYTHON_ENV)
    if given:
        return given
    if is_ready(env_dir()):
        return str(env_python(env_dir()))
    if os.environ.get("CI"):
        from bary_comp.errors import BaryCompError

        try:
            python, _ = setup(report=lambda line: print(f"bary-comp scene --setup: {line}"))
        except BaryCompError as exc:
            unavailable(f"bary-comp scene --setup failed: {exc}")
        return str(python)
    unavailable(f"no bpy wheel environment: run bary-comp scene --setup, or set ${BPY_PYTHON_ENV}")
    raise AssertionError("unreachable")
