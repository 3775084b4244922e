"""Rendering on a Dask distributed cluster.

Each task renders a few frames on a worker: the worker makes its own plan for those frames (the
pre-flight reads only their headers and the neighbours a temporal filter needs) and writes image
files straight to the shared storage, under temporary names renamed when complete. For a video
the workers send back the frames' planes and the client encodes them in order. Workers need
bary-comp installed and the inputs and outputs at the same paths as the client.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections import deque

from bary_comp.errors import BaryCompError, Interrupted, RenderError, UsageError
from bary_comp.pipeline.inputs import Inputs
from bary_comp.pipeline.malloc import keep_freed_memory
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import Plan, make_plan_for
from bary_comp.pipeline.runner import FrameRenderer, Progress, RenderSummary, new_summary, open_video

TASKS_PER_WORKER = 4  # enough to balance the load, few enough that each task's pre-flight is cheap


def render_chunk(
    inputs: Inputs, output: str, options: RenderOptions, frames: tuple[int, ...]
) -> list[tuple[int, object, dict]]:
    """Render ``frames`` on a worker; returns (frame, planes or None, NaN/Inf counts) per frame."""
    # The client checked the outputs already; other workers' finished frames are expected.
    opts = dataclasses.replace(options, frames=frames, overwrite=True, skip_existing=False)
    keep_freed_memory()
    renderer = FrameRenderer(make_plan_for(inputs, output, opts))
    results: list[tuple[int, object, dict]] = []
    for unit in renderer.units(list(frames), 1):  # temporal chains: the chunk band by band
        for result in renderer.render(unit):
            results.append((result.frame, result.planes, result.nonfinite))
    return results


def _warm_up() -> None:
    """Import the heavy modules on every worker at once, not inside each worker's first task."""
    import cv2  # noqa: F401
    import OpenImageIO  # noqa: F401

    import bary_comp.pipeline.runner  # noqa: F401


def dask_client(scheduler: str | None, workers: int):
    """A client of the scheduler at ``scheduler``, or of a local cluster of ``workers`` processes
    (then also the cluster, to close after the client)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise UsageError("--scheduler/--dask need Dask: pip install 'bary-comp[dask]'") from None
    if scheduler:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError) as exc:
            raise UsageError(f"--scheduler: cannot reach the Dask scheduler at {scheduler} ({exc})") from None
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    )
    return Client(cluster), cluster


def worker_count(client, workers: int) -> int:
    """How many workers the scheduler has (``workers`` while it reports none yet)."""
    return max(1, len(client.scheduler_info().get("workers", {})) or workers)


def task_result(future, first: int, last: int, error: type[BaryCompError]):
    """A Dask task's result. bary-comp's own errors pass through; any other failure of the
    worker is one ``error`` line naming the task's frames ``first``-``last``."""
    try:
        return future.result()
    except BaryCompError:
        raise
    except Exception as exc:  # noqa: BLE001 - a worker's failure is one line naming the frames
        raise error(f"a Dask worker failed on frames {first}-{last}: {type(exc).__name__}: {exc}") from None


def run_distributed(
    plan: Plan,
    inputs: Inputs | None = None,
    *,
    scheduler: str | None,
    progress: Progress | None = None,
    cancel: threading.Event | None = None,
) -> RenderSummary:
    """Render ``plan`` on a Dask cluster. The workers plan their frames from ``inputs`` (the
    plan's own ``specs`` by default)."""
    inputs = plan.specs if inputs is None else inputs
    out = plan.output
    summary, frames = new_summary(plan)
    client, cluster = dask_client(scheduler, plan.options.workers)
    start = time.perf_counter()
    writer = None
    pending: deque = deque()
    try:
        n_workers = worker_count(client, plan.options.workers)
        per_task = max(1, -(-len(frames) // (n_workers * TASKS_PER_WORKER)))
        chunks = [tuple(frames[i : i + per_task]) for i in range(0, len(frames), per_task)]
        client.run(_warm_up)
        if out.is_video:
            writer = open_video(plan)
        todo = iter(chunks)

        def submit_next() -> None:
            chunk = next(todo, None)
            if chunk is not None:
                pending.append(
                    (chunk, client.submit(render_chunk, inputs, out.spec, plan.options, chunk, pure=False, retries=0))
                )

        for _ in range(2 * n_workers):
            submit_next()
        while pending:
            chunk, future = pending.popleft()
            results = task_result(future, chunk[0], chunk[-1], RenderError)
            for frame, planes, counts in results:
                if writer is not None:
                    writer.write_planes(planes)
                if counts:
                    summary.nonfinite[frame] = counts
                summary.frames_rendered += 1
                if progress is not None:
                    progress(summary.frames_rendered, len(frames), frame)
            if cancel is not None and cancel.is_set():
                raise Interrupted(
                    f"stopped after {summary.frames_rendered} of {len(frames)} frames",
                    signum=int(getattr(cancel, "signum", 2)),
                )
            submit_next()
        if writer is not None:
            writer.close()
            writer = None
    finally:
        for _, future in pending:
            future.cancel()
        if writer is not None:
            writer.discard()
        client.close()
        if cluster is not None:
            cluster.close()
        summary.seconds = time.perf_counter() - start
    return summary
