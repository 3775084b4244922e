"""The linter, the formatter check and the type checker run as part of the suite, so CI, a
newcomer and pre-commit all hold the tree to the same rules (configured in pyproject.toml)."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.environment import unavailable

ROOT = Path(__file__).resolve().parent.parent
COMMANDS = {
    "ruff check": ["ruff", "check", "."],
    "ruff format": ["ruff", "format", "--check", "."],
    "mypy": ["mypy"],  # the paths come from [tool.mypy] files
}


@pytest.mark.parametrize("name", COMMANDS)
def test_tool_reports_nothing(name):
    program, *args = COMMANDS[name]
    # the tool beside this interpreter (the venv's), else one on PATH
    local = Path(sys.executable).with_name(program)
    found = str(local) if local.exists() else shutil.which(program)
    if found is None:
        unavailable(f"{program} is not installed (pip install -e '.[test]')")
    proc = subprocess.run([found, *args], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, f"{name} found problems:\n{proc.stdout}\n{proc.stderr}"
