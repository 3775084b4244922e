"""``bary-comp scene --setup``: an environment of its own for the bpy wheel (Blender as a Python
module), in the user cache folder.

The wheel is built for CPython 3.11 and pins ``numpy<2``, so it cannot share bary-comp's own
environment: it gets a virtual environment at ``$XDG_CACHE_HOME/bary-comp/blender-5.0.1`` (else
``~/.cache/...``), installed by pip, which takes its usual options and environment
(``PIP_FIND_LINKS``, ``PIP_INDEX_URL``, ``PIP_NO_INDEX`` ...), so a CI or an offline machine
points it at its own wheels. Running it again when the environment is ready does nothing.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from bary_comp.errors import BlenderNotFound, RenderError

WHEEL_VERSION = "5.0.1"
WHEEL_PYTHON = (3, 11)
REQUIREMENTS = (f"bpy=={WHEEL_VERSION}", "numpy<2")
READY = ".bary-comp-ready"  # written once bpy imports; holds the Blender version
_PRIVATE_ENV = ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP", "VIRTUAL_ENV", "PYTHONSAFEPATH")


def cache_home() -> Path:
    """The user cache folder: ``$XDG_CACHE_HOME``, else ``~/.cache``."""
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg) if xdg and os.path.isabs(xdg) else Path.home() / ".cache"


def env_dir() -> Path:
    return cache_home() / "bary-comp" / f"blender-{WHEEL_VERSION}"


def env_python(folder: Path) -> Path:
    return folder / "bin" / "python"


def is_ready(folder: Path) -> bool:
    return (folder / READY).is_file() and env_python(folder).exists()


def clean_environment() -> dict[str, str]:
    """This process's environment without what points a Python at bary-comp's own packages (the
    bpy wheel's Python and Blender's own must find their numpy, not ours)."""
    env = {k: v for k, v in os.environ.items() if k not in _PRIVATE_ENV}
    env["PYTHONNOUSERSITE"] = "1"
    return env


def _base_python() -> str:
    """A CPython 3.11 to make the environment from: this one, else ``python3.11`` on PATH."""
    if sys.version_info[:2] == WHEEL_PYTHON and sys.implementation.name == "cpython":
        return sys.executable
    found = shutil.which("python{}.{}".format(*WHEEL_PYTHON))
    if found is None:
        raise BlenderNotFound(
            "the bpy {} wheel needs CPython {}.{}, which is not on PATH (python{}.{}); install it, or install "
            "Blender and give --blender PATH".format(WHEEL_VERSION, *WHEEL_PYTHON, *WHEEL_PYTHON)
        )
    return found


def _run(command: Sequence[str], report: Callable[[str], None], what: str) -> None:
    """Run ``command``, passing each line of its output to ``report``; a failure names ``what``."""
    try:
        child = subprocess.Popen(
            list(command),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            errors="replace",
            env=clean_environment(),
        )
    except OSError as exc:
        raise RenderError(f"--setup: cannot run {command[0]} ({exc.strerror or exc})") from None
    lines: list[str] = []
    with child:
        assert child.stdout is not None
        for line in child.stdout:
            lines.append(line.rstrip())
            report(line.rstrip())
    if child.returncode != 0:
        shown = "\n    ".join(lines[-10:])
        raise RenderError(f"--setup: {what} failed (exit {child.returncode}):\n    {shown}")


def setup(
    pip_options: Sequence[str] = (),
    *,
    folder: Path | None = None,
    report: Callable[[str], None] = lambda line: None,
) -> tuple[Path, str]:
    """Make (or find ready) the bpy environment; returns its Python and the Blender version."""
    folder = env_dir() if folder is None else folder
    python = env_python(folder)
    if is_ready(folder):
        version = (folder / READY).read_text(encoding="utf-8").strip()
        report(f"ready: Blender {version} in {folder}")
        return python, version
    if folder.exists():
        report(f"removing the unfinished environment {folder}")
        shutil.rmtree(folder)
    folder.parent.mkdir(parents=True, exist_ok=True)
    report(f"making a Python environment in {folder}")
    _run([_base_python(), "-m", "venv", str(folder)], report, "making the virtual environment")
    report(f"installing {' and '.join(REQUIREMENTS)} with pip (the bpy wheel is about 370 MB)")
    _run(
        [str(python), "-m", "pip", "install", "--disable-pip-version-check", *pip_options, *REQUIREMENTS],
        report,
        "pip install",
    )
    check = subprocess.run(
        [str(python), "-c", "import bpy; print(bpy.app.version_string)"],
        capture_output=True,
        text=True,
        errors="replace",
        env=clean_environment(),
    )
    if check.returncode != 0:
        last = (check.stderr.strip().splitlines() or ["no output"])[-1]
        raise RenderError(f"--setup: bpy does not import in {folder}: {last}")
    version = check.stdout.strip().splitlines()[-1]
    (folder / READY).write_text(version + "\n", encoding="utf-8")
    report(f"ready: Blender {version} in {folder}")
    return python, version
