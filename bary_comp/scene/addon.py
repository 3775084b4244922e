"""``bary-comp blender-addon -o FILE.zip``: the scene stage as a Blender add-on.

The zip holds every file of ``bary_comp/scene/inblender/`` (no caches) in its one top-level
folder ``bary_comp_scene/``, the add-on's module and its 4.2+ extension id (its
``blender_manifest.toml`` at the top of that folder; 3.4 reads ``bl_info``); ``addon/`` in it is
the panel, operators and property groups over the same functions the command runs
(docs/scene-protocol.md, "Changes").
"""

from __future__ import annotations

import io
import os
import zipfile
from pathlib import Path

from bary_comp.errors import UsageError
from bary_comp.io.tempfiles import write_atomic

INBLENDER = Path(__file__).resolve().parent / "inblender"
TOP = "bary_comp_scene"
_LEFT_OUT = ("__pycache__",)


def addon_files() -> list[Path]:
    """The files of the add-on, in a stable order."""
    return sorted(
        p
        for p in INBLENDER.rglob("*")
        if p.is_file() and not any(part in _LEFT_OUT for part in p.parts) and p.suffix not in (".pyc", ".pyo")
    )


def addon_zip() -> bytes:
    """The zip's bytes; the same files give the same bytes (fixed times, sorted names)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in addon_files():
            info = zipfile.ZipInfo(f"{TOP}/{path.relative_to(INBLENDER).as_posix()}", date_time=(2026, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            archive.writestr(info, path.read_bytes())
    return buffer.getvalue()


def write_addon(output: str | os.PathLike, *, overwrite: bool = False) -> int:
    """Write the add-on's zip to ``output``; returns how many files it holds."""
    path = os.fspath(output)
    if not path.lower().endswith(".zip"):
        raise UsageError("-o: the add-on is a .zip file (Blender installs add-ons from zips)", path=path)
    if os.path.isdir(path):
        raise UsageError("-o: a directory; give a file name such as bary_comp_scene.zip", path=path)
    if os.path.lexists(path) and not overwrite:
        raise UsageError("-o: already exists; use --overwrite to replace it", path=path)
    files = addon_files()
    if not any(p.name == "__init__.py" and p.parent == INBLENDER for p in files):
        raise UsageError(f"the add-on's package {INBLENDER} has no __init__.py: this installation is incomplete")
    write_atomic(path, addon_zip())
    return len(files)
