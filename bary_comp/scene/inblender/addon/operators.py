"""The add-on's operators. Each runs a child process: run from a script (or Blender in the
background) it waits for it; from the panel it runs modal, Blender stays usable, the status bar
shows the progress and Esc stops the child.

``bary_comp.render_passes`` saves a copy of the file and renders it with main.py, the script
bary-comp itself runs (so the user's scene is never changed); ``bary_comp.composite`` runs
``bary-comp render DIR/shot.toml -o OUTPUT`` where ``bary-comp scene`` wrote a shot, else
``bary-comp DIR/T0 DIR/T1 DIR/W -o OUTPUT``.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
from typing import Any

import bpy

from ..errors import SceneError
from . import jobs, requests
from .properties import ADDON

MAIN = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "main.py")


def script_command(request: str, result: str) -> list[str]:
    """main.py run by this Blender: its executable, or (Blender as a Python module) this Python."""
    binary = bpy.app.binary_path
    if binary and os.path.basename(binary).lower().startswith("blender"):
        return [binary, "--background", "--factory-startup", "--python-exit-code", "3", "--python", MAIN, "--"] + [
            "--request",
            request,
            "--result",
            result,
        ]
    return [sys.executable, MAIN, "--request", request, "--result", result]


class _JobOperator(bpy.types.Operator):
    _job: jobs.Job | None = None
    _timer: Any = None
    _done = 0
    _total = 0

    def start(self, context: Any) -> jobs.Job | None:
        raise NotImplementedError

    def finish(self, context: Any, code: int) -> set[str]:
        raise NotImplementedError

    def progress(self, lines: list[str]) -> None:
        pass

    def execute(self, context: Any) -> set[str]:
        try:
            self._job = self.start(context)
        except SceneError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        if self._job is None:
            return {"CANCELLED"}
        code = self._job.wait()
        self.progress(self._job.lines)
        return self.finish(context, code)

    def invoke(self, context: Any, event: Any) -> set[str]:
        try:
            self._job = self.start(context)
        except SceneError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        if self._job is None:
            return {"CANCELLED"}
        manager = context.window_manager
        self._timer = manager.event_timer_add(0.25, window=context.window)
        manager.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context: Any, event: Any) -> set[str]:
        assert self._job is not None
        if event.type == "ESC":
            self._job.stop()
            self._end(context)
            self.report({"WARNING"}, f"{self.bl_label}: stopped")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        self.progress(self._job.new_lines())
        if context.workspace is not None:
            context.workspace.status_text_set(f"{self.bl_label}: {self._done}/{self._total or '?'} (Esc stops)")
        if not self._job.done():
            return {"PASS_THROUGH"}
        code = self._job.wait()
        self._end(context)
        return self.finish(context, code)

    def _end(self, context: Any) -> None:
        if self._timer is not None:
            context.window_manager.event_timer_remove(self._timer)
        if context.workspace is not None:
            context.workspace.status_text_set(None)


class RenderPasses(_JobOperator):
    """Render T0, T1 and W (and W per light) of this scene into the passes folder"""

    bl_idname = "bary_comp.render_passes"
    bl_label = "Render passes"

    _folder = ""
    _result = ""
    _passes_dir = ""

    def start(self, context: Any) -> jobs.Job | None:
        scene = context.scene
        settings = scene.bary_comp
        if not settings.t0_painting or not settings.t1_painting:
            self.report({"ERROR"}, "set the T0 and T1 paintings first")
            return None
        self._passes_dir = os.path.abspath(bpy.path.abspath(settings.passes_dir))
        self._folder = tempfile.mkdtemp(prefix="bary-comp-")
        blend = os.path.join(self._folder, "scene.blend")
        bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True)
        request = requests.build(scene, blend, self._passes_dir)
        self._total = len(request["frames"]) * len(request["passes"])
        request_path = os.path.join(self._folder, "request.json")
        with open(request_path, "w", encoding="utf-8") as handle:
            json.dump(request, handle)
        self._result = os.path.join(self._folder, "result.json")
        return jobs.Job(script_command(request_path, self._result))

    def progress(self, lines: list[str]) -> None:
        self._done += sum(1 for e in jobs.events(lines) if e.get("event") == "frame")

    def finish(self, context: Any, code: int) -> set[str]:
        try:
            with open(self._result, encoding="utf-8") as handle:
                result = json.load(handle)
        except (OSError, ValueError):
            result = {"ok": False, "error": f"Blender died while rendering the passes (exit {code})"}
        finally:
            shutil.rmtree(self._folder, ignore_errors=True)
        if code != 0 or not result.get("ok"):
            self.report({"ERROR"}, result.get("error") or f"rendering the passes failed (exit {code})")
            return {"CANCELLED"}
        written = result["written"]
        self.report({"INFO"}, f"rendered {', '.join(written)} into {self._passes_dir}")
        return {"FINISHED"}


class Composite(_JobOperator):
    """Composite the passes with bary-comp (in its own process) into the Composite output"""

    bl_idname = "bary_comp.composite"
    bl_label = "Composite"

    overwrite: bpy.props.BoolProperty(name="Overwrite", default=True)  # type: ignore[valid-type]
    _output = ""

    def start(self, context: Any) -> jobs.Job | None:
        settings = context.scene.bary_comp
        program = context.preferences.addons[ADDON].preferences.bary_comp_path or "bary-comp"
        found = shutil.which(bpy.path.abspath(program))
        if found is None:
            self.report({"ERROR"}, f"no bary-comp at {program!r}: set its path in the add-on's preferences")
            return None
        folder = os.path.abspath(bpy.path.abspath(settings.passes_dir))
        output = os.path.abspath(bpy.path.abspath(settings.output))
        shot = os.path.join(folder, "shot.toml")
        if os.path.isfile(shot):
            command = [found, "render", shot, "-o", output]
        else:
            missing = [p for p in ("T0", "T1", "W") if not os.path.isdir(os.path.join(folder, p))]
            if missing:
                self.report({"ERROR"}, f"{folder} has no {', '.join(missing)}: render the passes first")
                return None
            command = [found, *(os.path.join(folder, p) for p in ("T0", "T1", "W")), "-o", output]
        if self.overwrite:
            command.append("--overwrite")
        self._output = output
        return jobs.Job(command, cwd=folder)

    def finish(self, context: Any, code: int) -> set[str]:
        if code != 0:
            lines = [line for line in (self._job.lines if self._job else []) if line.strip()]
            self.report({"ERROR"}, lines[-1] if lines else f"bary-comp failed (exit {code})")
            return {"CANCELLED"}
        self.report({"INFO"}, f"composited {self._output}")
        return {"FINISHED"}
