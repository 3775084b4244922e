"""Errors that reach the user as one clear line, never as a traceback.

Every error names what is wrong and, where it applies, the file and the frame. The exit code is
part of the error: 2 for usage errors and bad input found before any work (pre-flight), 1 for
failures during the run.
"""

from __future__ import annotations

import os


class BaryCompError(Exception):
    """Base of every error bary-comp reports to a user."""

    exit_code = 1
    problems: list[BaryCompError]  # set on a pre-flight error that joins several problems

    def __init__(self, message: str, *, path: str | os.PathLike | None = None, frame: int | None = None):
        super().__init__(message)
        self.message = message
        self.path = None if path is None else os.fspath(path)
        self.frame = frame

    def __reduce__(self):
        # Errors cross process boundaries (Dask workers) with their file and frame.
        return (_rebuild, (type(self), self.message, self.path, self.frame, self.exit_code))

    def __str__(self) -> str:
        where = []
        if self.path is not None:
            where.append(self.path)
        if self.frame is not None:
            where.append(f"frame {self.frame}")
        return f"{', '.join(where)}: {self.message}" if where else self.message


def _rebuild(cls, message, path, frame, exit_code):
    error = BaryCompError.__new__(cls)
    BaryCompError.__init__(error, message, path=path, frame=frame)
    error.exit_code = exit_code
    return error


class UsageError(BaryCompError):
    """The command line or a setting is wrong (exit 2)."""

    exit_code = 2


class InputError(BaryCompError):
    """An input is missing, unreadable or inconsistent, found before work starts (exit 2)."""

    exit_code = 2


class ImageReadError(BaryCompError):
    """A file could not be read as an image."""


class RenderError(BaryCompError):
    """A failure while rendering or writing (exit 1)."""


class Interrupted(BaryCompError):
    """The run was stopped by a signal (exit 130 for SIGINT, 143 for SIGTERM)."""

    def __init__(self, message: str, *, signum: int):
        super().__init__(message)
        self.exit_code = 128 + signum


class BlenderNotFound(UsageError):
    """No Blender to run the scene stage with (exit 2: set one up, then run again)."""


class BlenderFailed(RenderError):
    """Blender died, or the script bary-comp runs in it failed, while rendering (exit 1)."""
