"""The one error the scene script reports as bad input (exit 2), naming file, object and frame."""

from __future__ import annotations

# main.py's exit codes (docs/scene-protocol.md): 0 done, 2 bad input, 3 an unexpected exception.
EXIT_DONE = 0
EXIT_BAD_INPUT = 2
EXIT_UNEXPECTED = 3


class SceneError(Exception):
    """Bad input found inside Blender: a scene it cannot open, a missing camera, object or painting."""

    def __init__(self, message: str, *, path: str | None = None, object: str | None = None, frame: int | None = None):
        super().__init__(message)
        self.message = message
        self.path = path
        self.object = object
        self.frame = frame

    def __str__(self) -> str:
        where = [w for w in (self.path, None if self.object is None else f"object {self.object!r}") if w]
        if self.frame is not None:
            where.append(f"frame {self.frame}")
        return f"{', '.join(where)}: {self.message}" if where else self.message
