"""The two Blenders every test here runs on, and one batch of renders per Blender.

``blender`` is Debian's 3.4 executable or the 5.0 bpy wheel (tests/scene/conftest.py finds them;
a missing one skips with the reason, and fails under CI). ``rendered`` builds every test scene
of cases.py and renders every request of every case in one start of that Blender (batch.py), so
the start-up (1-3 s) is paid once; each test then compares its case's files with a reference.
"""

from __future__ import annotations

import json
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from tests.scene.inblender import cases

HERE = Path(__file__).resolve().parent
MAIN = HERE.parents[2] / "bary_comp" / "scene" / "inblender" / "main.py"
BATCH = HERE / "batch.py"
_PRIVATE = ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "PYTHONSTARTUP")


@dataclass(frozen=True)
class Blender:
    name: str  # "3.4" or "5.0"
    program: str
    wheel: bool

    def command(self, script: Path | str, *args: str) -> list[str]:
        if self.wheel:
            return [self.program, str(script), *args]
        return [
            self.program,
            "--background",
            "--factory-startup",
            "--python-exit-code",
            "3",
            "--python",
            str(script),
            "--",
            *args,
        ]

    def run(self, script: Path | str, *args: str, timeout: float = 240) -> subprocess.CompletedProcess:
        return subprocess.run(
            self.command(script, *args), capture_output=True, text=True, timeout=timeout, env=environment()
        )


def environment() -> dict[str, str]:
    """Blender's environment: nothing that points a Python at bary-comp's own packages."""
    return {k: v for k, v in os.environ.items() if k not in _PRIVATE}


@pytest.fixture(scope="session", params=["3.4", "5.0"])
def blender(request) -> Blender:
    if request.param == "3.4":
        return Blender("3.4", request.getfixturevalue("blender_executable"), wheel=False)
    return Blender("5.0", request.getfixturevalue("bpy_python"), wheel=True)


class Rendered:
    """One Blender's renders of every case: the results, exit codes and files."""

    def __init__(self, blender: Blender, root: Path, codes: list[int], runs: list[tuple[str, str]]):
        self.blender = blender
        self.root = root
        self._codes = dict(zip(runs, codes))

    def folder(self, case: str, run: str) -> Path:
        return self.root / case / run

    def code(self, case: str, run: str) -> int:
        return self._codes[(case, run)]

    def result(self, case: str, run: str) -> dict:
        return json.loads((self.folder(case, run) / "result.json").read_text(encoding="utf-8"))

    def image(self, case: str, run: str, name: str, frame: int) -> np.ndarray:
        path = self.folder(case, run) / "out" / name / f"{name}.{frame:04d}.exr"
        assert path.is_file(), f"{path} was not written; result: {self.result(case, run)}"
        return cases.read_exr(path)


@pytest.fixture(scope="session")
def rendered(blender, tmp_path_factory) -> Rendered:
    root = tmp_path_factory.mktemp(f"scenes-{blender.name}")
    scenes, runs = cases.prepare(root, blender.name)
    job = root / "job.json"
    job.write_text(
        json.dumps(
            {
                "scenes": scenes,
                "runs": [[str(root / c / r / "request.json"), str(root / c / r / "result.json")] for c, r in runs],
                "codes": str(root / "codes.json"),
            }
        ),
        encoding="utf-8",
    )
    proc = blender.run(BATCH, str(job), timeout=600)
    codes_path = root / "codes.json"
    assert proc.returncode == 0 and codes_path.is_file(), (
        f"the batch failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    )
    return Rendered(blender, root, json.loads(codes_path.read_text()), runs)
