"""``render()``, the library's entry point: plan, then run the plan on this process's threads or on Dask."""

from __future__ import annotations

import threading
from collections.abc import Sequence

from bary_comp.errors import UsageError
from bary_comp.pipeline.distributed import run_distributed
from bary_comp.pipeline.inputs import Inputs, Light, Ramp, even_knots, light_inputs, ramp_inputs, three_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan_for
from bary_comp.pipeline.runner import Progress, RenderSummary, run_plan
from bary_comp.settings import RampBasis

_FORMS = "give t0, t1 and w; or base and lights; or ramp and w; or inputs"


def render(
    t0: str | None = None,
    t1: str | None = None,
    w: str | None = None,
    output: str | None = None,
    *,
    base: str | None = None,
    lights: Sequence[Light] | None = None,
    ramp: Sequence[str] | None = None,
    knots: Sequence[float] | None = None,
    basis: RampBasis | str = RampBasis.linear,
    inputs: Inputs | None = None,
    progress: Progress | None = None,
    cancel: threading.Event | None = None,
    scheduler: str | None = None,
    dask: bool = False,
    **options,
) -> RenderSummary:
    """Render ``output`` from one of the forms of inputs:

    - ``render(t0, t1, w, output)``: one light, C = T1*W + T0*(1-W);
    - ``render(output=..., base=T0, lights=[Light(name, painting, weight, chain=...), ...])``:
      several lights, C = T0 + sum_i W_i (T1_i - T0), ``weights=`` the policy;
    - ``render(output=..., ramp=[P0, P1, ...], w=W, knots=(0, 0.4, 1), basis="linear")``: a
      tonal ramp (knots evenly spaced by default), C = sum_k B_k(W) P_k;
    - ``render(output=..., inputs=...)``: an :class:`~bary_comp.pipeline.inputs.Inputs`.

    ``options`` are those of :class:`RenderOptions` (the command line's, by their Python names).
    ``scheduler`` (a Dask address) or ``dask=True`` (a local Dask cluster) render on Dask instead
    of this process's threads."""
    if output is None:
        raise UsageError(f"render() needs an output (output=...); {_FORMS}")
    opts = RenderOptions(**options)
    specs = _inputs(opts, t0, t1, w, base, lights, ramp, knots, basis, inputs)
    plan = make_plan_for(specs, output, opts)
    if scheduler or dask:
        return run_distributed(plan, scheduler=scheduler, progress=progress, cancel=cancel)
    return run_plan(plan, progress=progress, cancel=cancel)


def _inputs(
    opts: RenderOptions,
    t0: str | None,
    t1: str | None,
    w: str | None,
    base: str | None,
    lights: Sequence[Light] | None,
    ramp: Sequence[str] | None,
    knots: Sequence[float] | None,
    basis: RampBasis | str,
    inputs: Inputs | None,
) -> Inputs:
    """The one form of inputs the arguments give; any other mix is a usage error."""
    named = (("t0", t0), ("t1", t1), ("w", w), ("base", base), ("lights", lights), ("ramp", ramp), ("knots", knots))
    given = {name for name, value in named if value is not None} | ({"inputs"} if inputs is not None else set())
    if inputs is not None and given == {"inputs"}:
        return inputs
    if base is not None and lights is not None and given == {"base", "lights"}:
        if opts.chain is not None:
            raise UsageError("render(): with lights=, give each Light its own chain (Light(..., chain=...))")
        return light_inputs(base, list(lights), opts)
    if ramp is not None and w is not None and given <= {"ramp", "w", "knots"}:
        paths = list(ramp)
        if not paths:
            raise UsageError("render(): a ramp needs two or more paintings, got none")
        spacing = tuple(knots) if knots is not None else even_knots(len(paths))
        return ramp_inputs(paths, w, Ramp(spacing, basis), opts)
    if t0 is not None and t1 is not None and w is not None and given == {"t0", "t1", "w"}:
        return three_inputs(t0, t1, w, opts)
    raise UsageError(f"render() got {', '.join(sorted(given)) or 'no inputs'}: {_FORMS}")
