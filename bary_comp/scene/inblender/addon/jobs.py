"""A child process whose output lines the add-on reads as they come, without blocking Blender:
main.py's progress events, or bary-comp's messages."""

from __future__ import annotations

import json
import os
import queue
import subprocess
import threading
from typing import Any

from ..protocol import EVENT_PREFIX


class Job:
    def __init__(self, command: list[str], cwd: str | None = None):
        self.command = command
        self.lines: list[str] = []
        self._queue: queue.Queue[str] = queue.Queue()
        self.process = subprocess.Popen(
            command,
            cwd=cwd,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            errors="replace",
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self._queue.put(line.rstrip("\n"))
        self.process.stdout.close()

    def new_lines(self) -> list[str]:
        lines = []
        while True:
            try:
                lines.append(self._queue.get_nowait())
            except queue.Empty:
                break
        self.lines.extend(lines)
        return lines

    def done(self) -> bool:
        return self.process.poll() is not None and not self._reader.is_alive()

    def wait(self) -> int:
        code = self.process.wait()
        self._reader.join()
        self.new_lines()
        return code

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
        self.wait()


def events(lines: list[str]) -> list[dict[str, Any]]:
    found = []
    for line in lines:
        if line.startswith(EVENT_PREFIX):
            try:
                found.append(json.loads(line[len(EVENT_PREFIX) :]))
            except ValueError:
                continue
    return found
