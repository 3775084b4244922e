"""Outputs are written under a temporary name beside their final path and renamed when complete,
so that an interrupted run never leaves a truncated file under a real name.

A temporary file lives in a hidden folder ``.bctmp-PID-N/`` next to its final path and keeps its
final file name (some formats, such as DPX, store the file name in their header, so the result
is the same whatever the temporary folder was called). Folders left by a killed run are removed
by the next run that writes to the same place.
"""

from __future__ import annotations

import itertools
import os
import re
import shutil
import threading

from bary_comp.errors import RenderError

_counter = itertools.count()
_live: set[str] = set()
_lock = threading.Lock()
TEMP_PREFIX = ".bctmp-"
_TEMP_DIR = re.compile(r"^\.bctmp-(\d+)-\d+$")


def temp_path_for(path: str) -> str:
    folder, name = os.path.split(os.path.abspath(path))
    tmp_dir = os.path.join(folder, f"{TEMP_PREFIX}{os.getpid()}-{next(_counter)}")
    os.mkdir(tmp_dir)
    with _lock:
        _live.add(tmp_dir)
    return os.path.join(tmp_dir, name)


def done(tmp: str) -> None:
    """Forget a temporary file (renamed into place or abandoned) and remove its folder."""
    tmp_dir = os.path.dirname(tmp)
    with _lock:
        _live.discard(tmp_dir)
    shutil.rmtree(tmp_dir, ignore_errors=True)


def remove_all() -> None:
    """Remove every temporary file still in flight (on interruption or failure)."""
    with _lock:
        dirs = list(_live)
        _live.clear()
    for tmp_dir in dirs:
        shutil.rmtree(tmp_dir, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale(folder: str) -> list[str]:
    """Remove temporary folders of runs that no longer exist (killed with -9, power loss)."""
    removed: list[str] = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = _TEMP_DIR.match(name)
        if m and int(m.group(1)) != os.getpid() and not _alive(int(m.group(1))):
            shutil.rmtree(os.path.join(folder, name), ignore_errors=True)
            removed.append(name)
    return removed


def write_atomic(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` under a temporary name, then rename it into place."""
    tmp = None
    try:
        tmp = temp_path_for(path)
        with open(tmp, "wb") as handle:
            handle.write(data)
        os.replace(tmp, path)
    except OSError as exc:
        raise RenderError(f"writing failed ({exc.strerror or exc})", path=path) from None
    finally:
        if tmp is not None:
            done(tmp)
