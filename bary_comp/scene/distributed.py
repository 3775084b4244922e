"""The scene stage's renders on a Dask cluster: each request's frames cut into ranges, one Blender
per range on a worker.

A worker renders into the cache's folder and moves each finished frame to its key there, so the
cache (``--cache DIR``) and the scene and paintings must be on storage every worker sees at the
same paths, and every worker needs the same Blender (the same ``--blender``/``--blender-python``
path, or its own ``bary-comp scene --setup``). The client lays the frames out in the passes
folder as the ranges come back.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bary_comp.errors import BlenderFailed, Interrupted
from bary_comp.pipeline.distributed import dask_client, task_result, worker_count
from bary_comp.scene.blender import Blender
from bary_comp.scene.cache import Cache, FrameKey
from bary_comp.scene.stage import OnFrame, Renderer, RenderGroup, StageProgress, render_into_cache

#: Frame ranges per worker: enough to balance the load, few enough that Blender's start-up and
#: the scene's loading (once per range) stay small beside the render.
RANGES_PER_WORKER = 2


def render_range(
    blender: Blender, cache_root: str, request: dict[str, Any], keys: dict[FrameKey, str]
) -> list[FrameKey]:
    """On a worker: render ``request`` into the cache at ``cache_root``; the frames it kept."""
    return render_into_cache(blender, Cache(cache_root), request, keys)


def split(group: RenderGroup, parts: int) -> list[RenderGroup]:
    """``group`` as up to ``parts`` groups of consecutive frames."""
    frames = list(group.request["frames"])
    size = max(1, -(-len(frames) // max(1, parts)))
    out = []
    for i in range(0, len(frames), size):
        chunk = set(frames[i : i + size])
        passes = []
        for entry in group.request["passes"]:
            own = [f for f in entry.get("frames", frames) if f in chunk]
            if own:
                passes.append({**entry, "frames": own})
        keys = {item: key for item, key in group.keys.items() if item[1] in chunk}
        out.append(RenderGroup({**group.request, "frames": sorted(chunk), "passes": passes}, keys))
    return out


def dask_renderer(
    blender: Blender,
    cache: Cache,
    *,
    scheduler: str | None,
    workers: int,
    progress: StageProgress | None = None,
    cancel: threading.Event | None = None,
) -> Renderer:
    """A renderer that sends frame ranges of each group to Dask workers."""

    def render(groups: Sequence[RenderGroup], on_frame: OnFrame) -> None:
        if not groups:
            return
        client, cluster = dask_client(scheduler, workers)
        pending: deque = deque()
        try:
            n_workers = worker_count(client, workers)
            for group in groups:
                for entry in group.request["passes"]:
                    if progress is not None:
                        progress.pass_started(entry["name"], len(entry.get("frames", group.request["frames"])))
                for part in split(group, n_workers * RANGES_PER_WORKER):
                    future = client.submit(
                        render_range, blender, str(Path(cache.root)), part.request, part.keys, pure=False, retries=0
                    )
                    pending.append((part, future))
            while pending:
                part, future = pending.popleft()
                frames = part.request["frames"]
                done = task_result(future, frames[0], frames[-1], BlenderFailed)
                for name, frame in done:
                    on_frame(name, frame, part.keys[(name, frame)])
                    if progress is not None:
                        progress.frame_done(name, frame)
                if cancel is not None and cancel.is_set():
                    raise Interrupted(
                        "stopped; the frame ranges the workers finished are kept",
                        signum=int(getattr(cancel, "signum", 2)),
                    )
        finally:
            for _, future in pending:
                future.cancel()
            client.close()
            if cluster is not None:
                cluster.close()

    return render
