"""``render()``, the library's entry point: plan, then run the plan on this process's threads or on Dask."""

from __future__ import annotations

import threading

from compositor.pipeline.distributed import run_distributed
from compositor.pipeline.options import RenderOptions
from compositor.pipeline.plan import make_plan
from compositor.pipeline.runner import Progress, RenderSummary, run_plan


def render(
    t0: str,
    t1: str,
    w: str,
    output: str,
    *,
    progress: Progress | None = None,
    cancel: threading.Event | None = None,
    scheduler: str | None = None,
    dask: bool = False,
    **options,
) -> RenderSummary:
    """Render ``output`` from the three inputs; ``options`` are those of :class:`RenderOptions`
    (the command line's, by their Python names). ``scheduler`` (a Dask address) or ``dask=True``
    (a local Dask cluster) render on Dask instead of this process's threads."""
    plan = make_plan(t0, t1, w, output, RenderOptions(**options))
    if scheduler or dask:
        return run_distributed(plan, (t0, t1, w), scheduler=scheduler, progress=progress, cancel=cancel)
    return run_plan(plan, progress=progress, cancel=cancel)
