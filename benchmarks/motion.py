"""Flicker and ghosting of the pattern filters per motion mode, on a synthetic moving scene.

    python -m benchmarks.motion [--frames 24] [--out docs/motion.md]

The scene (T0 flat 0.1, T1 flat 0.9, so the composite shows W's pattern alone): a static, softly
shaded background W, and a textured disc of W moving right by ``SPEED_PX`` a frame. Each
pattern filter (dither, halftone, grain, paper, granulate) runs with ``motion=fixed``,
``boil`` (every frame), ``boil:boil_frames=2`` (on twos) and ``flow`` (anchored every 8
frames); the neighbour frames come from the same scene, as the pipeline gives them.

- **flicker**: mean absolute frame-to-frame change of the composite (linear, 0-1) over the
  static pixels (the background, 12 px clear of the disc in both frames). 0 is a still picture.
- **ghosting**: mean absolute change of the composite *along the motion*, ``|C_f(x) -
  C_f-1(x - v)|``, over the disc's inside (6 px clear of its rim in both frames): how much the
  pattern slides over or boils on a moving object instead of moving with it (a pattern fixed to
  the screen shows as a "shower door"). 0 is a pattern carried exactly.

Both are averaged over frame pairs 2..N (frame 1 has no predecessor).

A second table (``--flat``) repeats ``fixed`` and ``flow`` on a harder scene: the disc's W is flat
(one plain material, as W renders often are), so W's optical flow has only the rim to follow,
while T1 (the lit painting) carries a texture that moves with the disc; ``flow_guide=t1``
follows T1's flow instead. T1 also feeds the composite there (T0 flat 0.1).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

H, W = 180, 320
SPEED_PX = 3
RADIUS_PX = 50

FILTERS = {
    "dither": "dither=method=blue-noise",
    "halftone": "halftone=dots_per_100px=14",
    "grain": "grain=strength=0.3",
    "paper": "paper=strength=0.3",
    "granulate": "granulate=strength=0.3",
}
MODES = {
    "fixed": "motion=fixed",
    "boil": "motion=boil:boil_frames=1",
    "boil on twos": "motion=boil:boil_frames=2",
    "flow": "motion=flow:anchor_frames=8",
}


def centre_x(frame: int) -> float:
    return 70.0 + SPEED_PX * frame


def scene_w(frame: int, flat: bool = False) -> np.ndarray:
    """Linear W of one frame: the shaded background with the moving disc (textured, or flat)."""
    y, x = np.mgrid[0:H, 0:W].astype(np.float32)
    w = 0.35 + 0.25 * (x / W) + 0.05 * np.sin(y / 23.0)
    u = x - centre_x(frame)
    v = y - H / 2
    tex = 0.6 + 0.15 * np.sin(u / 4.0) * np.cos(v / 5.0) + 0.1 * np.sin((u + 2 * v) / 9.0)
    w = np.where(u * u + v * v < RADIUS_PX**2, 0.6 if flat else tex, w)
    return np.clip(w, 0, 1)[:, :, None].astype(np.float32) ** 2.2  # sRGB-like values, made linear


def _noise(seed: int, width: int) -> np.ndarray:
    import cv2

    n = cv2.GaussianBlur(np.random.default_rng(seed).random((H, width)).astype(np.float32), (0, 0), 5.0)
    return (n - n.mean()) / n.std()


def scene_t1(frame: int) -> np.ndarray:
    """Linear T1 of the flat scene: a static painted texture, and the disc's own moving with it."""
    y, x = np.mgrid[0:H, 0:W].astype(np.float32)
    ground = _noise(11, W)
    disc = np.roll(_noise(12, W + 2 * SPEED_PX * 64), SPEED_PX * frame, axis=1)[:, :W]
    inside = (x - centre_x(frame)) ** 2 + (y - H / 2) ** 2 < RADIUS_PX**2
    t = np.where(inside, disc, ground)
    return np.repeat(np.clip(0.8 + 0.1 * t, 0, 1)[:, :, None], 1, axis=2).astype(np.float32) ** 2.2


def masks(frame: int) -> tuple[np.ndarray, np.ndarray]:
    y, x = np.mgrid[0:H, 0:W].astype(np.float32)
    d_now = np.hypot(x - centre_x(frame), y - H / 2)
    d_before = np.hypot(x - centre_x(frame - 1), y - H / 2)
    static = (d_now > RADIUS_PX + 12) & (d_before > RADIUS_PX + 12)
    inside = (d_now < RADIUS_PX - 6) & (d_before < RADIUS_PX - 6)
    return static, inside


def composite(w: np.ndarray, t1: np.ndarray | float = 0.9) -> np.ndarray:
    return 0.1 + np.clip(w, 0, 1) * (t1 - 0.1)


def measure(text: str | None, frames: int, flat: bool = False) -> tuple[float, float]:
    from bary_comp import filters
    from bary_comp.filters import FrameContext

    chain = filters.parse(text) if text else filters.Chain([])
    r = chain.radius_frames
    cache = {f: scene_w(f, flat) for f in range(1, frames + 1)}
    t1 = {f: scene_t1(f) if flat else np.full((H, W, 1), 0.9, np.float32) for f in cache}
    out = {}
    for f in range(1, frames + 1):
        offsets = [o for o in range(-r, r + 1) if f + o in cache]
        ctx = FrameContext(
            frame=f,
            guides={"t1": t1[f]},
            neighbours={o: cache[f + o] for o in offsets},
            neighbour_guides={o: {"t1": t1[f + o]} for o in offsets},
        )
        out[f] = composite(chain(cache[f], ctx), t1[f])
    flicker, ghost = [], []
    for f in range(2, frames + 1):
        static, inside = masks(f)
        diff = np.abs(out[f] - out[f - 1])[:, :, 0]
        flicker.append(float(diff[static].mean()))
        carried = np.abs(out[f] - np.roll(out[f - 1], SPEED_PX, axis=1))[:, :, 0]
        ghost.append(float(carried[inside].mean()))
    return float(np.mean(flicker)), float(np.mean(ghost))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="flicker and ghosting per motion mode")
    ap.add_argument("--frames", type=int, default=24)
    ap.add_argument("--out", type=Path, help="write the Markdown table here")
    ap.add_argument("--flat", action="store_true", help="the flat-W scene, flow of W against flow of T1")
    a = ap.parse_args(argv)
    if a.flat:
        return flat_table(a)
    rows = ["| filter | motion | flicker (static) | ghosting (moving) |", "| --- | --- | --- | --- |"]
    f0, g0 = measure(None, a.frames)
    rows.append(f"| none | | {f0:.4f} | {g0:.4f} |")
    for name, text in FILTERS.items():
        for mode, opts in MODES.items():
            f, g = measure(f"{text}:{opts}", a.frames)
            rows.append(f"| {name} | {mode} | {f:.4f} | {g:.4f} |")
            print(rows[-1], flush=True)
    table = "\n".join(rows) + "\n"
    if a.out:
        a.out.write_text(table)
    else:
        print(table)
    return 0


def flat_table(a) -> int:
    rows = ["| filter | motion | flicker (static) | ghosting (moving) |", "| --- | --- | --- | --- |"]
    f0, g0 = measure(None, a.frames, flat=True)
    rows.append(f"| none | | {f0:.4f} | {g0:.4f} |")
    modes = {
        "fixed": "motion=fixed",
        "flow of W": "motion=flow:anchor_frames=8",
        "flow of T1": "motion=flow:anchor_frames=8:flow_guide=t1",
    }
    for name, text in FILTERS.items():
        for mode, opts in modes.items():
            f, g = measure(f"{text}:{opts}", a.frames, flat=True)
            rows.append(f"| {name} | {mode} | {f:.4f} | {g:.4f} |")
            print(rows[-1], flush=True)
    table = "\n".join(rows) + "\n"
    if a.out:
        a.out.write_text(table)
    else:
        print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
