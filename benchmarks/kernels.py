"""Micro-benchmarks: the blend kernels against a memory-bandwidth floor, and each W filter / preset.

    python -m benchmarks.kernels [--width 1920 --height 1080] [--repeats 20] [--json k.json]

Times are the minimum of N calls (``time.perf_counter``), one frame each, in one process.

blend: ``bary_comp.pipeline.blend.composite(t0, t1, w, out=out)`` on float32 H x W x 3. It must at least
read three frames and write one; the floor is ``np.copyto`` of a two-frame buffer into another
(two frames read, two written: the same four frames of memory traffic). ``x floor`` is the
kernel's time over the floor's, ``GB/s`` counts the four frames of minimum traffic.

lights and ramps: ``composite_lights`` with K lights, ``limit_weights`` (normalize) and
``composite_ramp`` with N paintings, each against the floor of its own traffic (``np.copyto``
of as many frames as it reads and writes, at least: K = 4 lights with 3-channel weights read
nine frames and write one, so the floor copies five into five).

filters: every ``filters.REGISTRY`` entry built by ``filters.parse(name)`` with its defaults, and
every ``filters.PRESETS`` chain, applied to a 1080p W with a FrameContext carrying guides (t0, t1,
w) and, for temporal filters, neighbours. Entries that cannot be built or run are listed with the
error, so this runs (and says what is missing) while the library is being written.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def best_of(fn, n: int, budget_s: float = 20.0) -> tuple[float, int]:
    """Minimum wall time of up to n calls (fewer when one call is slow); returns (s, calls)."""
    fn()  # warm-up: page faults, caches, lazy imports
    best, calls, spent = float("inf"), 0, 0.0
    while calls < n and (calls < 2 or spent < budget_s):
        t = time.perf_counter()
        fn()
        dt = time.perf_counter() - t
        best, calls, spent = min(best, dt), calls + 1, spent + dt
    return best, calls


def frames(width: int, height: int):
    from benchmarks.data import display_frame, srgb_to_linear

    t0, t1, w = (srgb_to_linear(display_frame(s, 1001, width, height)) for s in ("T0", "T1", "W"))
    return t0, t1, w


def blend(width: int, height: int, repeats: int, log=print) -> dict:
    try:
        from bary_comp import composite
    except Exception as e:  # noqa: BLE001
        log(f"  blend: skipped ({type(e).__name__}: {e})")
        return {"skipped": str(e)}
    t0, t1, w = frames(width, height)
    out = np.empty_like(t0)
    frame_bytes = t0.nbytes
    src = np.ones(2 * t0.size, np.float32)
    dst = np.empty_like(src)
    res = {"shape": list(t0.shape), "frame_mb": frame_bytes / 2**20}
    t_floor, _ = best_of(lambda: np.copyto(dst, src), repeats)
    res["copy_floor_ms"] = t_floor * 1e3
    cases = {
        "composite(out=out)": lambda: composite(t0, t1, w, out=out),
        "composite() allocating": lambda: composite(t0, t1, w),
        "composite(out=t0c) in place": None,
        "composite(w 1-channel)": None,
    }
    t0c = t0.copy()
    cases["composite(out=t0c) in place"] = lambda: composite(t0c, t1, w, out=t0c)
    w1 = np.ascontiguousarray(w[:, :, :1])
    cases["composite(w 1-channel)"] = lambda: composite(t0, t1, w1, out=out)
    log(
        f"  blend {width}x{height}x3 float32 ({frame_bytes / 2**20:.1f} MiB a frame); "
        f"floor np.copyto of 2 frames: {t_floor * 1e3:.2f} ms = {4 * frame_bytes / t_floor / 1e9:.1f} GB/s"
    )
    for name, fn in cases.items():
        t, _ = best_of(fn, repeats)
        res[name] = {"ms": t * 1e3, "x_floor": t / t_floor, "gb_s": 4 * frame_bytes / t / 1e9}
        log(f"    {name:<30} {t * 1e3:8.2f} ms  x floor {t / t_floor:5.2f}  ({4 * frame_bytes / t / 1e9:5.1f} GB/s)")
    return res


def lights_and_ramps(width: int, height: int, repeats: int, log=print) -> dict:
    from bary_comp.pipeline.blend import composite, composite_lights, composite_ramp, limit_weights

    t0, t1, w = frames(width, height)
    rng = np.random.default_rng(1)
    paintings = [t1] + [np.clip(t1 * rng.uniform(0.5, 1.5), 0, 1).astype(np.float32) for _ in range(4)]
    weights = [np.ascontiguousarray(np.roll(w, 97 * k, axis=1) * 0.5) for k in range(4)]
    out = np.empty_like(t0)
    floors: dict[int, float] = {}

    def floor(frames_moved: int) -> float:
        """np.copyto of frames_moved/2 frames into as many: that much memory traffic."""
        if frames_moved not in floors:
            src = np.ones(frames_moved // 2 * t0.size, np.float32)
            dst = np.empty_like(src)
            floors[frames_moved] = best_of(lambda: np.copyto(dst, src), repeats)[0]
        return floors[frames_moved]

    cases = {  # name: (call, frames read + written)
        "composite (one light)": (lambda: composite(t0, t1, w, out=out), 4),
        "composite_lights K=1": (lambda: composite_lights(t0, paintings[:1], weights[:1], out=out), 4),
        "composite_lights K=4": (lambda: composite_lights(t0, paintings[:4], weights, out=out), 10),
        "limit_weights K=4 normalize": (lambda: limit_weights(weights, "normalize"), 8),
        "composite_ramp linear N=2": (lambda: composite_ramp([t0, t1], w, (0, 1), clamp=True, out=out), 4),
        "composite_ramp linear N=3": (
            lambda: composite_ramp([t0, paintings[1], t1], w, (0, 0.4, 1), clamp=True, out=out),
            5,
        ),
        "composite_ramp bernstein N=3": (
            lambda: composite_ramp([t0, paintings[1], t1], w, (0, 0.4, 1), "bernstein", clamp=True, out=out),
            5,
        ),
        "composite_ramp linear N=5": (
            lambda: composite_ramp([t0, *paintings[1:4], t1], w, (0, 0.2, 0.5, 0.7, 1), clamp=True, out=out),
            7,
        ),
    }
    log(f"  lights and ramps {width}x{height}x3 float32, 3-channel weights")
    res = {}
    for name, (fn, moved) in cases.items():
        t, _ = best_of(fn, repeats)
        ratio = t / floor(moved + moved % 2)
        res[name] = {"ms": t * 1e3, "frames_moved": moved, "x_floor": ratio}
        log(f"    {name:<30} {t * 1e3:8.2f} ms  x floor of {moved} frames {ratio:5.2f}")
    return res


def w_filters(width: int, height: int, repeats: int, log=print) -> dict:
    try:
        from bary_comp import filters
        from bary_comp.filters.base import FrameContext
    except Exception as e:  # noqa: BLE001 - ImportError, or a library that fails while importing
        log(f"  filters: skipped ({type(e).__name__}: {e})")
        return {"skipped": str(e)}
    t0, t1, w = frames(width, height)
    todo = {}
    for name in sorted(getattr(filters, "REGISTRY", {})):
        todo[f"filter {name}"] = lambda name=name: filters.parse(name)
    for name in sorted(getattr(filters, "PRESETS", {})):
        todo[f"preset {name}"] = lambda name=name: filters.PRESETS[name]
    if not todo:
        log("  filters: REGISTRY / PRESETS are empty or missing")
        return {"skipped": "no REGISTRY / PRESETS"}
    res = {}
    for label, make in todo.items():
        try:
            chain = make()
            radius = int(getattr(chain, "radius_frames", 0) or 0)
            neighbours = {k: w for k in range(-radius, radius + 1)} if radius else {}
            ctx = FrameContext(frame=1001, guides={"t0": t0, "t1": t1, "w": w}, neighbours=neighbours)
            t, calls = best_of(lambda chain=chain, ctx=ctx: chain(w, ctx), repeats if repeats < 5 else 5)
        except Exception as e:  # noqa: BLE001 - a half-written library must not stop the run
            res[label] = {"error": f"{type(e).__name__}: {e}"}
            log(f"    {label:<30} error: {type(e).__name__}: {str(e)[:100]}")
            continue
        res[label] = {"ms": t * 1e3, "fps": 1 / t, "calls": calls, "radius_frames": radius}
        log(f"    {label:<30} {t * 1e3:9.1f} ms  ({1 / t:6.1f} frames/s, best of {calls})")
    return res


def run_all(width: int = 1920, height: int = 1080, repeats: int = 20, log=print) -> dict:
    return {
        "blend": blend(width, height, repeats, log),
        "lights_and_ramps": lights_and_ramps(width, height, repeats, log),
        "filters": w_filters(width, height, repeats, log),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="blend kernel and W filter micro-benchmarks")
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    res = run_all(a.width, a.height, a.repeats)
    if a.json:
        a.json.write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
