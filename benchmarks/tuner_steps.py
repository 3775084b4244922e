"""Where a tuner change spends its time: CPU per step of the request path, in the tuner's process.

The latency benchmark (``tuner_latency.py``) measures what the artist sees, which on a shared
machine is mostly the wait for a core. This one calls :meth:`TuneSession.render` in one thread
as the page's requests would, one change after another, under cProfile with process CPU time as
its clock (the time the tuner's own threads compute, which other work on the machine does not
inflate), and sums the time spent below each step of the path, per change:

- ``decode``: reading an input frame (cached after the first change of a frame);
- ``downscale``: the proxy inputs, each input area-averaged to the preview width once per frame;
- ``chain``: the W filters (one line per filter);
- ``blend``: the weights (clamp) and the composite;
- ``display``: the downscale of an exact view, the working space to sRGB and 8-bit codes;
- ``encode``: PNG or JPEG bytes.

A change asks for the views the page shows: ``single`` the composite, ``side`` W after the chain
and the composite (W as read names no chain, so a change does not ask for it again).
``--tree PATH`` runs another checkout of the project (``git archive`` of an earlier commit) in
the same process-less way: ``PYTHONPATH=PATH python -m benchmarks.tuner_steps``.

    python -m benchmarks.tuner_steps                    # 1920x1080 EXR, pointwise chain, proxies
    python -m benchmarks.tuner_steps --chain "hue=shift_deg=30,blur=sigma_px=3" --exact
"""

from __future__ import annotations

import argparse
import cProfile
import json
import pstats
import sys
import time
from pathlib import Path

#: step -> (file suffix, function name) whose cumulative time it is. A function may appear in
#: one step only; the first match of a call path counts (see _steps).
STEPS = {
    "decode": [("bary_comp/pipeline/load.py", "load")],
    "downscale": [("bary_comp/lookdev/tune/proxy.py", "load")],
    "chain": [("bary_comp/filters/base.py", "__call__"), ("bary_comp/filters/params.py", "__call__")],
    "blend": [("bary_comp/pipeline/blend.py", "blend_weights"), ("bary_comp/pipeline/blend.py", "composite")],
    "display": [("bary_comp/lookdev/tune/session.py", "_shown")],
    "encode": [("bary_comp/io/png.py", "encode_png"), ("~", "<imencode>")],
}
#: The filters' own ``_apply`` (one line each, inside ``chain``; a fused run's ``apply``).
APPLY = ("_apply", "apply")


def _steps(stats: pstats.Stats, changes: int) -> dict[str, float]:
    """Milliseconds per change below each step (the outermost call of the step's functions)."""
    out = {}
    raw = stats.stats  # (file, line, name) -> (cc, nc, tt, ct, callers)
    for step, functions in STEPS.items():
        total = 0.0
        for (file, _line, name), (_cc, _nc, _tt, ct, callers) in raw.items():
            if not any(file.endswith(suffix) and name == fn for suffix, fn in functions):
                continue
            # Count only calls not made from inside the same step (a filter calling a filter).
            inner = sum(
                c[3]
                for caller, c in callers.items()
                if any(caller[0].endswith(s) and caller[2] == f for s, f in functions)
            )
            total += ct - inner
        out[step] = total * 1000 / changes
    for (file, _line, name), (_cc, _nc, _tt, ct, _callers) in raw.items():
        if name == APPLY[file.endswith("oklab_plane.py")] and "/filters/" in file:
            out[f"  {Path(file).stem}"] = out.get(f"  {Path(file).stem}", 0.0) + ct * 1000 / changes
    return out


def run(args) -> dict:
    from bary_comp import filters
    from bary_comp.lookdev.tune import TuneSession
    from bary_comp.pipeline.options import RenderOptions
    from benchmarks import data

    sets = data.ensure(("exr",), width=args.width, height=args.height, frames=8, log=lambda *a: None)
    folders = [str(sets["exr"].dir(k)) for k in data.SEQUENCES]
    chain = filters.parse(args.chain)
    session = TuneSession(*folders, RenderOptions(chain=chain), preview_width=args.preview_width)
    views = {"single": ["composite"], "side": ["w_filtered", "composite"]}[args.layout]
    frame = session.plan.frames[0]
    first = chain.filters[0]
    param = args.param
    for view in ["w", *views]:  # what the page has on screen before the first change
        session.render(frame, chain, view, fmt=args.format, proxy=not args.exact)
    changes = []
    for i in range(args.changes):
        value = getattr(first, param) + (i + 1) * args.step
        changes.append(filters.Chain([type(first)(**{**_values(first), param: value}), *chain.filters[1:]]))
    profile = cProfile.Profile(time.process_time)
    wall = time.perf_counter()
    cpu = time.process_time()
    profile.enable()
    for changed in changes:
        for view in views:
            session.render(frame, changed, view, fmt=args.format, proxy=not args.exact)
    profile.disable()
    cpu = time.process_time() - cpu
    wall = time.perf_counter() - wall
    steps = _steps(pstats.Stats(profile), args.changes)
    return {
        "inputs": f"{args.width}x{args.height} EXR half ZIP (benchmarks/data.py)",
        "chain": args.chain,
        "layout": args.layout,
        "views": views,
        "proxy": not args.exact,
        "format": args.format,
        "changes": args.changes,
        "cpu_ms_per_change": round(cpu * 1000 / args.changes, 1),
        "wall_ms_per_change": round(wall * 1000 / args.changes, 1),
        "steps_ms_per_change": {k: round(v, 2) for k, v in steps.items()},
    }


def _values(f) -> dict:
    from bary_comp.filters.params import params_of

    return {p.name: getattr(f, p.name) for p in params_of(type(f))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.tuner_steps", description=__doc__.split("\n\n")[0])
    ap.add_argument("--chain", default="hue=shift_deg=30,saturation=factor=1.4")
    ap.add_argument("--param", default="shift_deg", help="option of the chain's first filter that changes")
    ap.add_argument("--step", type=float, default=1.0, help="how much it changes each time")
    ap.add_argument("--layout", choices=("single", "side"), default="side")
    ap.add_argument("--exact", action="store_true", help="exact views (full resolution, then downscaled)")
    ap.add_argument("--format", choices=("png", "jpeg"), default="png")
    ap.add_argument("--changes", type=int, default=30)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--preview-width", type=int, default=960)
    ap.add_argument("--json", help="write the result here")
    args = ap.parse_args(argv)
    result = run(args)
    kind = "exact" if args.exact else "proxy"
    print(
        f"{result['inputs']}, {args.chain}, {args.layout} ({' + '.join(result['views'])}), {kind}, "
        f"{args.preview_width} px, {args.format}, {args.changes} changes"
    )
    print(f"CPU {result['cpu_ms_per_change']} ms per change (wall {result['wall_ms_per_change']} ms, one thread)")
    for step, ms in result["steps_ms_per_change"].items():
        print(f"  {step:<14} {ms:8.2f} ms")
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
