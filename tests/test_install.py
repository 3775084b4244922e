"""The built wheel installs one top-level package, so it lives beside anything: here beside PyPI's
``filters`` ("Validation and data pipelines made easy"), whose ``filters/`` folder once took the
place of bary-comp's W filters.

The wheel (not an editable install) goes into a fresh virtual environment. bary-comp's own
dependencies come from this interpreter's site-packages through a ``.pth`` path line (a path line
adds the folder without running the ``.pth`` files in it, so this checkout's editable install stays
out); ``filters`` and its dependencies come from the package index as a user's ``pip install``
would get them.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SAMPLE = REPO / "sample_sequences"
COPY_IGNORED = shutil.ignore_patterns(
    ".git",
    ".venv",
    ".v",
    "build",
    "dist",
    "*.egg-info",
    "__pycache__",
    ".pytest_cache",
    ".hypothesis",
    ".data",
    ".gl",
    ".whl",
)

pytestmark = pytest.mark.slow


def _run(*argv: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    # Outside the checkout by default: ``python -c`` puts the working folder first on sys.path.
    result = subprocess.run([str(a) for a in argv], capture_output=True, text=True, cwd=cwd or Path(argv[0]).anchor)
    assert result.returncode == 0, f"{' '.join(map(str, argv))}\n{result.stdout}\n{result.stderr}"
    return result


@pytest.fixture(scope="module")
def wheel_env(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("install")
    source = root / "source"
    shutil.copytree(REPO, source, ignore=COPY_IGNORED)
    _run(sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", root / "dist", source)
    (wheel,) = (root / "dist").glob("bary_comp-*.whl")
    env = root / "env"
    _run(sys.executable, "-m", "venv", env)
    python = env / "bin" / "python"
    purelib = Path(_run(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])").stdout.strip())
    host = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (purelib / "zz_host_dependencies.pth").write_text("".join(f"{p}\n" for p in sorted(host)))
    _run(python, "-m", "pip", "install", "-q", "--no-deps", "--no-index", wheel)
    _run(python, "-m", "pip", "install", "-q", "filters")
    return env


def _render(env: Path, out: Path) -> None:
    _run(
        env / "bin" / "bary-comp",
        SAMPLE / "T0",
        SAMPLE / "T1",
        SAMPLE / "W",
        "-o",
        out / "c.####.png",
        "--frames",
        "1001-1003",
        "-q",
    )


def test_the_wheel_holds_one_top_level_package(wheel_env):
    python = wheel_env / "bin" / "python"
    code = "import importlib.metadata as m; print(m.distribution('bary-comp').read_text('top_level.txt') or '')"
    top = _run(python, "-c", code).stdout.split()
    files = _run(
        python, "-c", "import importlib.metadata as m; print('\\n'.join(str(f) for f in m.files('bary-comp')))"
    )
    roots = {
        line.split("/")[0] for line in files.stdout.split() if not line.startswith("..") and ".dist-info/" not in line
    }
    assert roots == {"bary_comp"}, roots
    assert top in ([], ["bary_comp"])


def test_renders_beside_pypi_filters_and_after_it_is_removed(wheel_env, tmp_path):
    python = wheel_env / "bin" / "python"
    where = _run(python, "-c", "import filters, bary_comp.filters as f; print(filters.__file__); print(f.__file__)")
    pypi_filters, ours = where.stdout.split()
    assert str(wheel_env) in pypi_filters and "bary_comp" not in pypi_filters
    assert str(wheel_env) in ours and ours.endswith("bary_comp/filters/__init__.py")
    _run(python, "-c", "from bary_comp.filters import parse; assert parse('blur=sigma_px=2').filters[0].sigma_px == 2")

    beside, after, reference = tmp_path / "beside", tmp_path / "after", tmp_path / "reference"
    _render(wheel_env, beside)
    _run(python, "-m", "pip", "uninstall", "-y", "-q", "filters")
    _render(wheel_env, after)
    _run(
        sys.executable,
        "-m",
        "bary_comp",
        SAMPLE / "T0",
        SAMPLE / "T1",
        SAMPLE / "W",
        "-o",
        reference / "c.####.png",
        "--frames",
        "1001-1003",
        "-q",
        cwd=REPO,
    )
    names = sorted(p.name for p in reference.iterdir())
    assert names == ["c.1001.png", "c.1002.png", "c.1003.png"]
    for name in names:
        assert (beside / name).read_bytes() == (reference / name).read_bytes() == (after / name).read_bytes()
