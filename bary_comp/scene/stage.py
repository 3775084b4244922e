"""One run of the scene stage: describe the scene, work out which frames of which passes the cache
lacks, have Blender render those, and lay every frame out in the passes folder.

Blender renders into a folder of its own inside the cache; as each frame's event arrives the frame
is moved to its key in the cache and linked into the passes folder, so a run stopped or killed at
any point keeps every frame Blender finished and shows no half-written one.
"""

from __future__ import annotations

import functools
import os
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from bary_comp.errors import BlenderFailed, InputError, UsageError
from bary_comp.io.sequence import format_frames
from bary_comp.recipe.scene_model import SceneOptions
from bary_comp.scene.blender import PROTOCOL, Blender, run_script
from bary_comp.scene.cache import Cache, FrameKey, digest_of, frame_keys
from bary_comp.scene.describe import Description, description_of
from bary_comp.scene.passes_dir import FrameState, PassesDir
from bary_comp.scene.request import SceneJob, describe_request, render_request

#: The scene files Blender opens or imports (USD where the build has it).
SCENE_EXTENSIONS = (".blend", ".glb", ".gltf", ".obj", ".fbx", ".usd", ".usda", ".usdc", ".usdz")


class StageProgress(Protocol):
    def pass_started(self, name: str, frames: int) -> None: ...

    def frame_done(self, name: str, frame: int) -> None: ...


def check_scene_file(path: str) -> None:
    """Before Blender starts: the scene file exists and is of a kind Blender reads."""
    if not path:
        raise UsageError("give the scene: a .blend, .glb/.gltf, .obj, .fbx or USD file, or a recipe with [scene]")
    if os.path.splitext(path)[1].lower() not in SCENE_EXTENSIONS:
        raise UsageError(f"not a scene file Blender reads (it reads {', '.join(SCENE_EXTENSIONS)})", path=path)
    if not os.path.isfile(path):
        raise InputError("the scene file does not exist", path=path)


def _stat(path: str) -> list[int] | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return [st.st_size, st.st_mtime_ns]


def describe_scene(
    blender: Blender,
    cache: Cache,
    options: SceneOptions,
    frames: Sequence[int] | None,
    *,
    cancel: threading.Event | None = None,
) -> Description:
    """The scene's description: from the cache when the scene's files are unchanged since it was
    made (no Blender starts), else from the script's ``describe``."""
    request = describe_request(options, frames)
    identity = {"protocol": PROTOCOL, "blender": str(blender), "program": _stat(blender.program), "request": request}
    key = digest_of({**identity, "scene": _stat(options.scene)})
    kept = cache.load_description(key)
    if kept is not None and all(_stat(p) == s for p, s in kept.get("files", {}).items()):
        return description_of(kept["result"], options.scene)
    workdir = cache.staging()
    try:
        run = run_script(blender, request, workdir, cancel=cancel, log_dir=cache.logs)
    finally:
        cache.release(workdir)
    description = description_of(run.result, options.scene)
    others = [f for f in description.files if os.path.abspath(f) != os.path.abspath(options.scene)]
    cache.save_description(key, {"result": run.result, "files": {f: _stat(f) for f in others}})
    return description


@dataclass
class StageSummary:
    """What a run of the stage did."""

    folder: Path
    frames: tuple[int, ...]
    passes: tuple[str, ...]
    rendered: dict[str, int] = field(default_factory=dict)  # frames Blender rendered, per pass
    from_cache: int = 0  # frames placed from the cache
    kept: int = 0  # frames the passes folder had already
    blender_runs: int = 0
    blender_seconds: float = 0.0  # Blender's processes, start to end
    render_seconds: float = 0.0  # the frames' renders alone, as Blender timed them
    describe_seconds: float = 0.0  # the scene described (or its description found in the cache)
    seconds: float = 0.0
    shot: Path | None = None

    def line(self) -> str:
        rendered = sum(self.rendered.values())
        parts = ", ".join(f"{n} {c}" for n, c in self.rendered.items() if c) or "none"
        return (
            f"bary-comp scene: {len(self.passes)} passes x {len(self.frames)} frames ({format_frames(self.frames)}) "
            f"in {self.folder}: {rendered} rendered ({parts}), {self.from_cache} from the cache, {self.kept} kept; "
            f"{self.seconds:.1f} s ({self.blender_seconds:.1f} s in Blender)"
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "folder": str(self.folder),
            "shot": None if self.shot is None else str(self.shot),
            "frames": list(self.frames),
            "passes": list(self.passes),
            "rendered": self.rendered,
            "from_cache": self.from_cache,
            "kept": self.kept,
            "blender_runs": self.blender_runs,
            "blender_seconds": round(self.blender_seconds, 3),
            "render_seconds": round(self.render_seconds, 3),
            "describe_seconds": round(self.describe_seconds, 3),
            "seconds": round(self.seconds, 3),
        }


def staged_file(folder: Path, name: str, frame: int) -> Path:
    """Where the script writes pass ``name``'s ``frame`` under its output folder."""
    return folder / name / f"{name}.{frame:04d}.exr"


def render_into_cache(
    blender: Blender,
    cache: Cache,
    request: dict[str, Any],
    keys: Mapping[FrameKey, str],
    *,
    on_frame: Callable[[str, int, str], None] | None = None,
    on_event: Callable[[dict[str, Any]], None] | None = None,
    cancel: threading.Event | None = None,
) -> list[FrameKey]:
    """Render ``request`` in a staging folder of the cache, moving each finished frame to its key
    (``keys``) as its event comes and telling ``on_frame`` (pass, frame, key). The frames Blender
    finished are kept whatever happens; returns them."""
    staging = cache.staging()
    request = {**request, "output": {"dir": str(staging)}}
    adopted: list[FrameKey] = []
    expected = [(p["name"], f) for p in request["passes"] for f in p.get("frames", request["frames"])]

    def adopt(name: str, frame: int) -> None:
        key = keys.get((name, frame))
        source = staged_file(staging, name, frame)
        if key is None or (name, frame) in adopted or not source.is_file():
            return
        cache.adopt(source, key)
        adopted.append((name, frame))
        if on_frame is not None:
            on_frame(name, frame, key)

    def event(e: dict[str, Any]) -> None:
        if e["event"] == "frame" and isinstance(e.get("pass"), str) and isinstance(e.get("frame"), int):
            adopt(e["pass"], e["frame"])
        if on_event is not None:
            on_event(e)

    try:
        run_script(blender, request, staging, on_event=event, cancel=cancel, log_dir=cache.logs)
    finally:
        for name, frame in expected:  # frames renamed into place whose event was lost with Blender
            adopt(name, frame)
        cache.release(staging)
    return adopted


@dataclass(frozen=True)
class RenderGroup:
    """One request to the script, and the key of every (pass, frame) it renders."""

    request: dict[str, Any]
    keys: dict[FrameKey, str]


def plan_renders(
    job: SceneJob, keys: Mapping[FrameKey, str], cache: Cache, wanted: Sequence[FrameKey]
) -> list[RenderGroup]:
    """The render the cache lacks, as one request (none when it lacks nothing): per pass, one
    frame of each key that ``wanted`` needs and the cache has not, at the pass's own samples."""
    by_pass: dict[str, list[int]] = {}
    seen: set[str] = set()
    for name, frame in wanted:
        key = keys[(name, frame)]
        if key in seen or cache.has(key):
            continue
        seen.add(key)
        by_pass.setdefault(name, []).append(frame)
    passes = [(spec, sorted(by_pass[spec.name])) for spec in job.passes if spec.name in by_pass]
    if not passes:
        return []
    request = render_request(job, passes, str(cache.root))
    return [RenderGroup(request, {(p.name, f): keys[(p.name, f)] for p, frames in passes for f in frames})]


OnFrame = Callable[[str, int, str], None]


class Renderer(Protocol):
    """Renders groups into the cache, telling ``on_frame`` of each frame as it is kept there."""

    def __call__(self, groups: Sequence[RenderGroup], on_frame: OnFrame) -> None: ...


def run_stage(
    job: SceneJob,
    blender: Blender,
    cache: Cache,
    folder: PassesDir,
    *,
    resume: bool = False,
    overwrite: bool = False,
    progress: StageProgress | None = None,
    cancel: threading.Event | None = None,
    renderer: Renderer | None = None,
) -> StageSummary:
    """Bring every pass's every frame of ``job`` into ``folder``: kept, placed from the cache, or
    rendered (only what the cache lacks). Frames of the folder it did not write are an error
    unless ``overwrite`` (replaced) or ``resume`` (kept)."""
    start = time.perf_counter()
    keys = frame_keys(job)
    summary = StageSummary(folder.root, job.frames, tuple(p.name for p in job.passes))
    wanted: list[FrameKey] = []
    foreign: list[Path] = []
    for spec in job.passes:
        for frame in job.frames:
            state = folder.state(spec.name, frame, keys[(spec.name, frame)])
            if state == FrameState.current or (resume and state != FrameState.missing):
                summary.kept += 1
            elif state == FrameState.foreign and not overwrite:
                foreign.append(folder.path(spec.name, frame))
            else:
                wanted.append((spec.name, frame))
    if foreign:
        shown = ", ".join(str(p) for p in foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise UsageError(
            f"the passes folder has frames bary-comp scene did not write ({shown}): give --overwrite to replace "
            "them or --resume to keep them",
            path=folder.root,
        )
    groups = plan_renders(job, keys, cache, wanted)
    todo: dict[str, list[FrameKey]] = {}
    for item in wanted:
        if cache.has(keys[item]):
            folder.place(cache, keys[item], *item)
            summary.from_cache += 1
        else:
            todo.setdefault(keys[item], []).append(item)

    def on_frame(name: str, frame: int, key: str) -> None:
        summary.rendered[name] = summary.rendered.get(name, 0) + 1
        for item in todo.pop(key, []):
            folder.place(cache, key, *item)

    frame_seconds: list[float] = []
    run = renderer or local_renderer(blender, cache, progress=progress, cancel=cancel, timing=frame_seconds)
    blender_start = time.perf_counter()
    try:
        run(groups, on_frame)
    finally:
        summary.blender_runs = len(groups)
        summary.blender_seconds = time.perf_counter() - blender_start if groups else 0.0
        summary.render_seconds = sum(frame_seconds)
    for key, items in todo.items():
        if not cache.has(key):
            name, frame = items[0]
            raise BlenderFailed(f"Blender finished without writing pass {name} frame {frame}")
        for item in items:  # another run (a farm's task) rendered it meanwhile
            folder.place(cache, key, *item)
            summary.from_cache += 1
    summary.seconds = time.perf_counter() - start
    return summary


def local_renderer(
    blender: Blender,
    cache: Cache,
    *,
    progress: StageProgress | None = None,
    cancel: threading.Event | None = None,
    timing: list[float] | None = None,
) -> Renderer:
    """Render each group in turn, here, with progress from the script's events (and each
    frame's render time, as Blender measured it, appended to ``timing``)."""

    def on_event(e: dict[str, Any], seen: dict[int, float]) -> None:
        frame, seconds = e.get("frame"), e.get("seconds")
        if e["event"] == "frame" and isinstance(frame, int) and isinstance(seconds, int | float):
            seen[frame] = max(seen.get(frame, 0.0), float(seconds))  # the passes of one render share it
        if progress is None or not isinstance(e.get("pass"), str):
            return
        if e["event"] == "pass" and isinstance(e.get("frames"), int):
            progress.pass_started(e["pass"], e["frames"])
        elif e["event"] == "frame" and isinstance(frame, int):
            progress.frame_done(e["pass"], frame)

    def render(groups: Sequence[RenderGroup], on_frame: OnFrame) -> None:
        for group in groups:
            seen: dict[int, float] = {}
            try:
                render_into_cache(
                    blender,
                    cache,
                    group.request,
                    group.keys,
                    on_frame=on_frame,
                    on_event=functools.partial(on_event, seen=seen),
                    cancel=cancel,
                )
            finally:
                if timing is not None:
                    timing.extend(seen.values())

    return render
