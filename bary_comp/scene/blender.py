"""Finding Blender and running the scene script in it, in a process of its own.

Two ways in (docs/scene-protocol.md): a Python that has the ``bpy`` module (the wheel, Blender as
a module; ``bary-comp scene --setup`` makes one in the user cache folder, the default) or a
``blender`` executable. Either way the script ``inblender/main.py`` gets a request file and
writes a result file; while it runs it prints progress events (``@bary-comp {json}``) on stdout
among Blender's own output, which is kept for error messages only. A crash of Blender is an error
of this process, never its death.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bary_comp.errors import BlenderFailed, BlenderNotFound, InputError, Interrupted
from bary_comp.scene.setup import WHEEL_VERSION, clean_environment, env_dir, env_python, is_ready

MAIN = Path(__file__).resolve().parent / "inblender" / "main.py"
EVENT = "@bary-comp "
PROTOCOL = 1
#: main.py's exit codes (docs/scene-protocol.md): bad input, and an unexpected exception in the script.
EXIT_BAD_INPUT = 2
EXIT_SCRIPT_ERROR = 3
#: Lines of Blender's own output kept for an error message.
KEPT_LINES = 400
SHOWN_LINES = 12

HOW_TO_GET = (
    f"run `bary-comp scene --setup` (it installs Blender {WHEEL_VERSION} as the bpy module for Python 3.11 "
    f"into {env_dir()}), or install Blender (apt-get install blender, or blender.org) and put `blender` on PATH "
    "or give --blender PATH; --blender-python PATH names a Python that has bpy"
)


@dataclass(frozen=True)
class Blender:
    """How to start Blender: a Python with the bpy module (``wheel``), or the executable."""

    program: str
    wheel: bool

    def command(self, request: str, result: str) -> list[str]:
        script = [str(MAIN)]
        if self.wheel:
            return [self.program, *script, "--request", request, "--result", result]
        return [
            self.program,
            "--background",
            "--factory-startup",
            "--python-exit-code",
            str(EXIT_SCRIPT_ERROR),
            "--python",
            *script,
            "--",
            "--request",
            request,
            "--result",
            result,
        ]

    def __str__(self) -> str:
        return f"{self.program} ({'Python with the bpy module' if self.wheel else 'Blender executable'})"


def _executable(path: str, option: str) -> str:
    found = shutil.which(path)
    if found is None:
        why = "is not executable" if os.path.exists(path) else "does not exist"
        raise BlenderNotFound(f"{option}: {path} {why}; {HOW_TO_GET}")
    return os.path.abspath(found)


def find_blender(*, blender: str | None = None, blender_python: str | None = None) -> Blender:
    """The Blender to run: ``--blender-python``, ``--blender``, the environment ``--setup`` made,
    else ``blender`` on PATH; :class:`BlenderNotFound` saying how to get one when there is none."""
    if blender is not None and blender_python is not None:
        raise BlenderNotFound("give --blender or --blender-python, not both")
    if blender_python is not None:
        return Blender(_executable(blender_python, "--blender-python"), wheel=True)
    if blender is not None:
        return Blender(_executable(blender, "--blender"), wheel=False)
    if is_ready(env_dir()):
        return Blender(str(env_python(env_dir())), wheel=True)
    on_path = shutil.which("blender")
    if on_path is not None:
        return Blender(os.path.abspath(on_path), wheel=False)
    raise BlenderNotFound(f"no Blender found: {HOW_TO_GET}")


def child_environment() -> dict[str, str]:
    """The environment Blender runs in: no path to bary-comp's packages, unbuffered output."""
    return {**clean_environment(), "PYTHONUNBUFFERED": "1"}


def parse_event(line: str) -> dict[str, Any] | None:
    """The event a line of the script's output carries (``@bary-comp {...}``), else ``None``.
    Blender may have printed part of a line of its own before it, so the marker is looked for
    anywhere in the line."""
    at = line.find(EVENT)
    if at < 0:
        return None
    try:
        event, _ = json.JSONDecoder().raw_decode(line[at + len(EVENT) :].strip())
    except json.JSONDecodeError:
        return None
    return event if isinstance(event, dict) and isinstance(event.get("event"), str) else None


_live: set[subprocess.Popen] = set()
_live_lock = threading.Lock()


def stop_all() -> None:
    """Kill every Blender this process started (on Ctrl-C): its frames in flight are lost, the
    frames it finished are kept (each is renamed into place only once complete)."""
    with _live_lock:
        children = list(_live)
    for child in children:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(child.pid, signal.SIGKILL)


class Tracker:
    """Which pass and frame Blender is on, from its events, for a crash's message."""

    def __init__(self, frames: Mapping[str, Sequence[int]]):
        self.frames = {name: list(fs) for name, fs in frames.items()}  # each pass's, in order
        self.passes: list[str] = []  # announced, in order (the passes of one render come together)
        self.done: dict[str, set[int]] = {}

    @classmethod
    def of(cls, request: Mapping[str, Any]) -> Tracker:
        every = request.get("frames") or []
        return cls({p["name"]: p.get("frames", every) for p in request.get("passes") or [] if "name" in p})

    def see(self, event: dict[str, Any]) -> None:
        name = event.get("pass")
        if not isinstance(name, str):
            return
        if event["event"] == "pass" and name not in self.passes:
            self.passes.append(name)
        elif event["event"] == "frame" and isinstance(event.get("frame"), int):
            self.done.setdefault(name, set()).add(event["frame"])

    def where(self) -> str:
        """The pass with the fewest frames done (the first announced of those), and its next frame."""
        unfinished = [p for p in self.passes if len(self.done.get(p, ())) < len(self.frames.get(p, ()))]
        if not unfinished:
            return "while loading the scene" if not self.passes else "after its last frame"
        current = min(unfinished, key=lambda p: len(self.done.get(p, ())))
        frame = next(f for f in self.frames[current] if f not in self.done.get(current, set()))
        return f"while rendering pass {current} frame {frame}"


@dataclass
class Run:
    """What a finished run of the script gave: its result, and Blender's output (for a log)."""

    result: dict[str, Any]
    output: list[str]
    seconds: float


def _read_result(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _tail(lines: Sequence[str]) -> str:
    shown = [line for line in lines if line.strip()][-SHOWN_LINES:]
    return ("; Blender's last output:\n    " + "\n    ".join(shown)) if shown else ""


def _save_log(log_dir: Path | None, lines: Sequence[str], detail: str | None) -> str:
    """Blender's output (and the script's traceback) in a file of ``log_dir``; its path, for a message."""
    if log_dir is None:
        return ""
    try:
        log_dir.mkdir(parents=True, exist_ok=True)
        path = log_dir / f"blender-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.log"
        path.write_text("\n".join(lines) + ("\n\n" + detail if detail else "") + "\n", encoding="utf-8")
    except OSError:
        return ""
    return f" (full log: {path})"


def run_script(
    blender: Blender,
    request: dict[str, Any],
    workdir: Path,
    *,
    on_event: Callable[[dict[str, Any]], None] | None = None,
    cancel: threading.Event | None = None,
    log_dir: Path | None = None,
) -> Run:
    """Run the scene script on ``request`` in ``workdir`` (its request and result files); every
    event goes to ``on_event`` as it comes. A non-zero exit is a :class:`BaryCompError`: bad input
    (the script's message, exit 2), a failure of the script or Blender's death (exit 1), a stop by
    ``cancel`` (set by a signal handler that also called :func:`stop_all`)."""
    workdir.mkdir(parents=True, exist_ok=True)
    request_path, result_path = workdir / "request.json", workdir / "result.json"
    request_path.write_text(json.dumps(request, indent=1), encoding="utf-8")
    with contextlib.suppress(FileNotFoundError):
        result_path.unlink()
    tracker = Tracker.of(request)
    output: deque[str] = deque(maxlen=KEPT_LINES)
    start = time.perf_counter()
    try:
        child = subprocess.Popen(
            blender.command(str(request_path), str(result_path)),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            env=child_environment(),
            cwd=workdir,
            start_new_session=True,  # a Ctrl-C reaches bary-comp alone, which stops Blender itself
            text=True,
            errors="replace",
            bufsize=1,
        )
    except OSError as exc:
        raise BlenderNotFound(f"cannot start {blender} ({exc.strerror or exc}); {HOW_TO_GET}") from None
    with _live_lock:
        _live.add(child)
    try:
        assert child.stdout is not None
        for line in child.stdout:
            event = parse_event(line)
            if event is None:
                output.append(line.rstrip("\n"))
                continue
            tracker.see(event)
            if on_event is not None:
                on_event(event)
        code = child.wait()
    finally:
        with _live_lock:
            _live.discard(child)
        if child.stdout is not None:
            child.stdout.close()
        if child.poll() is None:  # an exception in on_event: Blender must not outlive it
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(child.pid, signal.SIGKILL)
            child.wait()
    seconds = time.perf_counter() - start
    if cancel is not None and cancel.is_set():
        signum = int(getattr(cancel, "signum", signal.SIGINT))
        raise Interrupted(f"stopped {tracker.where()}; the frames Blender finished are kept", signum=signum)
    result = _read_result(result_path)
    lines = list(output)
    if code == 0 and result is not None and result.get("ok") is True:
        return Run(result, lines, seconds)
    if code == EXIT_BAD_INPUT and result is not None and isinstance(result.get("error"), str):
        frame = result.get("frame") if isinstance(result.get("frame"), int) else None
        path = result.get("path") if isinstance(result.get("path"), str) else None
        message = result["error"]
        if path is not None and path in message:  # the script's message names it already
            path = None
        raise InputError(message, path=path, frame=frame)
    if code == EXIT_SCRIPT_ERROR:
        result = result or {}
        detail = result.get("detail") if isinstance(result.get("detail"), str) else None
        log = _save_log(log_dir, lines, detail)
        what = result.get("error") if isinstance(result.get("error"), str) else "an unexpected error"
        raise BlenderFailed(f"the scene script failed in Blender {tracker.where()}: {what}{log}")
    if code == 0:
        log = _save_log(log_dir, lines, None)
        raise BlenderFailed(f"Blender exited without a result from the scene script{log}{_tail(lines)}")
    log = _save_log(log_dir, lines, None)
    raise BlenderFailed(
        f"Blender died {tracker.where()} (exit {code}); the frames before it are kept{log}{_tail(lines)}"
    )
