"""Cost per 1080p frame of the medium and halftone filters and of carried patterns, and memory
against sequence length with all of them in one chain.

    python -m benchmarks.medium [--repeats 3] [--memory-frames 12,48] [--skip-memory]

cost: each filter of ``CASES`` on one 1920x1080 frame of the benchmark sequences
(``benchmarks.data.display_frame``), called as the pipeline calls it (a FrameContext with the
t0/t1/w guides, and for ``motion=flow`` the W neighbours of its window, here frames 1001-1016
so that the optical flow sees real motion); the minimum of ``--repeats`` calls after a warm-up.
Each call has another frame number, so a boiling pattern is drawn anew on every call, as in a
render, while a fixed (or carried) one is made once and reused, as in a render.
OPENBLAS_NUM_THREADS=1, as bary-comp sets it, and OpenCV on one thread: the figure is the CPU
time of one frame on one core (``time.process_time``), which a loaded machine changes far less
than the wall time (printed beside it). A render runs ``--jobs`` such frames at once.

memory: ``python -m bary_comp`` renders PNG -> EXR, 960x540, the ``MEMORY_CHAIN`` (every new
filter, every pattern carried by the flow: a window of 7 + 7 + 3 + 3 frames), over the first
N frames of one sequence for each N of ``--memory-frames``; peak RSS of that process from
``os.wait4``. Flat means no filter keeps state that grows with the sequence.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

CASES = (
    "halftone",
    "halftone=mode=luma",
    "halftone=motion=boil",
    "halftone=motion=flow",
    "paper",
    "paper=motion=boil",
    "paper=motion=flow",
    "granulate",
    "granulate=motion=boil",
    "granulate=motion=flow",
    "darken_edges",
    "regions",
    "regions=method=felzenszwalb",
    "dither=method=blue-noise",
    "dither=method=blue-noise:motion=flow",
    "grain",
    "grain=motion=flow",
    "ink",
    "watercolour",
)
MEMORY_CHAIN = (
    "regions,darken_edges,granulate=motion=flow,halftone=motion=flow:anchor_frames=8,"
    "paper=motion=flow:anchor_frames=4,grain=motion=flow:anchor_frames=4"
)


def frame(seq: str, f: int, width: int = 1920, height: int = 1080) -> np.ndarray:
    from benchmarks.data import display_frame, srgb_to_linear

    return np.ascontiguousarray(srgb_to_linear(display_frame(seq, f, width, height)), dtype=np.float32)


def cost(repeats: int, log=print) -> list[tuple[str, float, float]]:
    import cv2

    from bary_comp import filters
    from bary_comp.filters import FrameContext

    cv2.setNumThreads(1)
    # Frame 1015: 7 frames after its anchor (1008) with the default anchor_frames=8, so a
    # carried pattern is sampled along the flow of 7 frames of motion.
    t0, t1, w = frame("T0", 1015), frame("T1", 1015), frame("W", 1015)
    rows = []
    for text in CASES:
        chain = filters.parse(text)
        r = chain.radius_frames
        nb = {o: (w if o == 0 else frame("W", 1015 + o)) for o in range(-r, r + 1) if 1001 <= 1015 + o <= 1016}
        guides = {"t0": t0, "t1": t1, "w": w}
        chain(w, FrameContext(frame=1015, guides=guides, neighbours=nb))
        cpu = wall = float("inf")
        for k in range(1, repeats + 1):
            ctx = FrameContext(frame=1015 + 5040 * k, guides=guides, neighbours=nb)  # 5040: 8 | 5040
            start, start_cpu = time.perf_counter(), time.process_time()
            chain(w, ctx)
            cpu = min(cpu, time.process_time() - start_cpu)
            wall = min(wall, time.perf_counter() - start)
        rows.append((text, cpu * 1e3, wall * 1e3))
        log(f"| `{text}` | {cpu * 1e3:.0f} ms | {wall * 1e3:.0f} ms |")
    return rows


def write_inputs(root: Path, frames: int) -> list[str]:
    import OpenImageIO as oiio

    from benchmarks.data import display_frame

    paths = []
    for seq in ("T0", "T1", "W"):
        folder = root / seq
        folder.mkdir(parents=True)
        for f in range(1001, 1001 + frames):
            d = np.rint(np.clip(display_frame(seq, f, 960, 540), 0, 1) * 255).astype(np.uint8)
            out = oiio.ImageOutput.create(str(folder / f"{seq.lower()}.{f}.png"))
            out.open(str(folder / f"{seq.lower()}.{f}.png"), oiio.ImageSpec(960, 540, 3, oiio.UINT8))
            out.write_image(d)
            out.close()
        paths.append(str(folder))
    return paths


def peak_rss_mb(argv: list[str]) -> tuple[float, float]:
    """(peak RSS in MB, wall seconds) of one process."""
    start = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(argv)} failed: {proc.stderr.read().decode()[-400:]}")
    return usage.ru_maxrss / 1024.0, time.perf_counter() - start


def memory(lengths: list[int], log=print) -> list[tuple[int, float, float]]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        inputs = write_inputs(Path(tmp) / "in", max(lengths))
        for n in lengths:
            out = Path(tmp) / f"out{n}" / "c.####.exr"
            mb, s = peak_rss_mb(
                [
                    sys.executable,
                    "-m",
                    "bary_comp",
                    *inputs,
                    "-o",
                    str(out),
                    "-q",
                    "--frames",
                    f"1001-{1000 + n}",
                    "-w",
                    MEMORY_CHAIN,
                ]
            )
            rows.append((n, mb, s))
            log(f"  {n:4d} frames: peak RSS {mb:6.0f} MB, {s:6.1f} s")
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--memory-frames", default="12,48")
    ap.add_argument("--skip-memory", action="store_true")
    ap.add_argument("--skip-cost", action="store_true")
    a = ap.parse_args(argv)
    if not a.skip_cost:
        print(
            f"cost per 1920x1080 frame (best of {a.repeats}):\n| filter | CPU, one thread | wall |\n| --- | --- | --- |"
        )
        cost(a.repeats)
    if not a.skip_memory:
        print(f"memory, 960x540 PNG -> EXR, -w {MEMORY_CHAIN}:")
        memory([int(x) for x in a.memory_frames.split(",")])
    return 0


if __name__ == "__main__":
    sys.exit(main())
