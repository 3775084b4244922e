"""What a long-running command shows and how it stops: progress bars on stderr (only on a
terminal) and the signal handling of the render and scene commands.

A first Ctrl-C (or SIGTERM) stops the run after the frames in flight (the scene stage stops
Blender at once instead: its finished frames are kept); a second stops at once, removing the
frames in flight.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

import typer

from bary_comp.cli.options import fail


class Progress:
    """A rich progress bar on stderr (frames, fps, ETA), only on a terminal."""

    def __init__(self, enabled: bool, total: int):
        self.bar = None
        if not enabled:
            return
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeRemainingColumn
        from rich.progress import Progress as Bar

        self.bar = Bar(
            TextColumn("[bold]bary-comp"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[fps]}"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            transient=True,
        )
        self.task = self.bar.add_task("render", total=total, fps="")
        self.bar.start()
        self._start = time.perf_counter()

    def __call__(self, done: int, total: int, frame: int) -> None:
        if self.bar is None:
            return
        elapsed = time.perf_counter() - self._start
        fps = f"{done / elapsed:.1f} fps" if elapsed > 0 else ""
        self.bar.update(self.task, completed=done, total=total, fps=fps)

    def stop(self) -> None:
        if self.bar is not None:
            self.bar.stop()


class PassProgress:
    """The scene stage's progress: a bar per pass Blender renders (frames, seconds a frame, ETA) on
    a terminal; elsewhere (a farm's log) one line per pass and per frame; nothing when ``quiet``."""

    def __init__(self, *, quiet: bool, terminal: bool):
        self.quiet = quiet
        self.bar = None
        self.tasks: dict[str, Any] = {}
        self.started: dict[str, float] = {}
        if quiet or not terminal:
            return
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeRemainingColumn
        from rich.progress import Progress as Bar

        self.bar = Bar(
            TextColumn("[bold]blender {task.description:>8}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[rate]}"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            transient=True,
        )
        self.bar.start()

    def pass_started(self, name: str, frames: int) -> None:
        self.started[name] = time.perf_counter()
        if self.bar is not None:
            self.tasks[name] = self.bar.add_task(name, total=frames, rate="")
        elif not self.quiet:
            typer.echo(f"bary-comp scene: rendering pass {name} ({frames} frames)", err=True)

    def frame_done(self, name: str, frame: int) -> None:
        if self.bar is not None and name in self.tasks:
            task = self.tasks[name]
            self.bar.advance(task)
            done = self.bar.tasks[task].completed
            rate = (time.perf_counter() - self.started[name]) / max(done, 1)
            self.bar.update(task, rate=f"{rate:.1f} s/frame")
        elif self.bar is None and not self.quiet:
            typer.echo(f"bary-comp scene: pass {name} frame {frame} done", err=True)

    def stop(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


class Cancel(threading.Event):
    """Set by the first signal; ``signum`` says which."""

    signum = signal.SIGINT


def install_signals(cancel: Cancel, on_first: Callable[[], None] | None = None, *, first_message: str | None = None):
    """Handle SIGINT and SIGTERM: the first sets ``cancel`` (and calls ``on_first``), a second
    removes the temporary files in flight and exits. Returns the handlers it replaced."""

    def handler(signum, frame):
        if cancel.is_set():
            from bary_comp.io.tempfiles import remove_all

            remove_all()
            typer.echo("bary-comp: stopped at once; frames in flight removed", err=True)
            os._exit(128 + signum)
        cancel.signum = signum
        cancel.set()
        if on_first is not None:
            on_first()
        typer.echo(
            first_message or "bary-comp: stopping after the frames in flight (signal again to stop at once)", err=True
        )

    return {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}


def restore_signals(previous) -> None:
    for sig, handler in previous.items():
        signal.signal(sig, handler)


def composite(plan, inputs, *, quiet: bool, scheduler: str | None, use_dask: bool):
    """Render ``plan`` here or on Dask (``scheduler``, ``use_dask``: $DASK_SCHEDULER_ADDRESS, else a
    local cluster), with a progress bar and the signal handling above; a failure exits with its
    code. Returns the render's summary."""
    from bary_comp.errors import BaryCompError
    from bary_comp.pipeline.runner import run_plan

    cancel = Cancel()
    previous = install_signals(cancel)
    bar = Progress(not quiet and sys.stderr.isatty(), len(plan.frames))
    try:
        address = scheduler or (os.environ.get("DASK_SCHEDULER_ADDRESS") if use_dask else None)
        if address or use_dask:
            from bary_comp.pipeline.distributed import run_distributed

            return run_distributed(plan, inputs, scheduler=address, progress=bar, cancel=cancel)
        return run_plan(plan, progress=bar, cancel=cancel)
    except BaryCompError as exc:
        bar.stop()
        fail(str(exc), exc.exit_code)
    finally:
        bar.stop()
        restore_signals(previous)
