"""Outputs are written under a temporary name beside their final path and renamed when complete,
so that an interrupted run never leaves a truncated file under a real name."""

from __future__ import annotations

import itertools
import os
import threading

_counter = itertools.count()
_live: set[str] = set()
_lock = threading.Lock()
TEMP_MARK = ".bctmp-"


def temp_path_for(path: str) -> str:
    """A hidden temporary name in the same folder, keeping the extension (formats go by it)."""
    folder, name = os.path.split(path)
    stem, ext = os.path.splitext(name)
    tmp = os.path.join(folder, f".{stem}{TEMP_MARK}{os.getpid()}-{next(_counter)}{ext}")
    with _lock:
        _live.add(tmp)
    return tmp


def done(tmp: str) -> None:
    with _lock:
        _live.discard(tmp)


def remove_all() -> None:
    """Remove every temporary file still in flight (on interruption)."""
    with _lock:
        paths = list(_live)
        _live.clear()
    for tmp in paths:
        try:
            os.unlink(tmp)
        except OSError:
            pass
