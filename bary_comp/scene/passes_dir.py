"""The passes folder: ``DIR/T0/T0.####.exr``, ``DIR/T1/...``, ``DIR/W/...`` and, with several
lights, ``DIR/W_<light>/``, ``DIR/W_world/`` and ``DIR/T1_<light>/``; frames numbered as the scene's.

Each frame placed here records the cache key it was rendered for in
``DIR/.bary-comp/keys/<pass>/<frame>`` (written before the frame, so a frame is never newer than
its record). A run keeps a frame whose key is current, replaces one of its own with another key
(the scene or a setting changed), and replaces a frame it did not write only with ``--overwrite``;
``--resume`` keeps every frame that is there.
"""

from __future__ import annotations

import os
from enum import Enum
from pathlib import Path

from bary_comp.errors import RenderError
from bary_comp.io.sequence import FramePattern
from bary_comp.io.tempfiles import write_atomic
from bary_comp.scene.cache import Cache, place_file

PAD = 4
RECORDS = Path(".bary-comp") / "keys"


class FrameState(Enum):
    current = "current"  # here, rendered for this key
    stale = "stale"  # here, written by bary-comp scene for another key
    foreign = "foreign"  # here, not written by bary-comp scene
    missing = "missing"


class PassesDir:
    """A passes folder."""

    def __init__(self, root: str | os.PathLike):
        self.root = Path(os.path.abspath(root))

    def pattern(self, name: str) -> FramePattern:
        return FramePattern(str(self.root / name / f"{name}."), PAD, ".exr")

    def path(self, name: str, frame: int) -> Path:
        return Path(self.pattern(name).path(frame))

    def _record(self, name: str, frame: int) -> Path:
        return self.root / RECORDS / name / str(frame)

    def recorded(self, name: str, frame: int) -> str | None:
        try:
            return self._record(name, frame).read_text(encoding="ascii").strip() or None
        except (OSError, UnicodeDecodeError):
            return None

    def state(self, name: str, frame: int, key: str) -> FrameState:
        if not self.path(name, frame).is_file():
            return FrameState.missing
        recorded = self.recorded(name, frame)
        if recorded is None:
            return FrameState.foreign
        return FrameState.current if recorded == key else FrameState.stale

    def place(self, cache: Cache, key: str, name: str, frame: int) -> None:
        """Put the cache's frame of ``key`` here as pass ``name``'s ``frame``."""
        record = self._record(name, frame)
        try:
            record.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RenderError(f"cannot write in the passes folder ({exc.strerror or exc})", path=self.root) from None
        write_atomic(str(record), key.encode("ascii"))
        place_file(cache.frame(key), self.path(name, frame))
