"""Render the denoise benchmark set once (Blender, two processes at a time); skips what exists.

    python -m benchmarks.denoise_data [--out benchmarks/.data/denoise] [--jobs 2] [--scenes a,b]

Each scene of ``benchmarks/denoise_scenes.py`` (160x90, frames 1-6): the paintings ``T0``,
``T1`` (16 samples per pixel), the weight at 4, 16 and 64 samples with Cycles' animated seed
(``W4a``, ``W16a``, ``W64a``), at 4 and 16 with a fixed seed (``W4f``, ``W16f``: the same noise
in every frame) and the reference at 1024 (``W1024a``). About 90 minutes on 2 busy cores, 36 MB
with the temporal set. ``quarry`` and ``cellar`` were rendered with
``--scenes quarry,cellar --passes W1024a,W64a,W16a,W4a,T0,T1`` (20 minutes; the spatial table
needs no fixed-seed pass).
The temporal set: ``--scenes stilllife-slow,studio-slow --passes W1024a,W16a,W16f,W4a,W4f,T0,T1``
(the light moving a tenth as far).
Blender is ``blender`` on PATH (Debian's 3.4.1), or ``--blender PATH``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "denoise_scenes.py"
DEFAULT_OUT = ROOT / "benchmarks" / ".data" / "denoise"
SCENES = ("stilllife", "room", "wall", "yard", "studio", "quarry", "cellar")
#: Pass name -> (samples per pixel, seed); the longest first, so two processes finish together.
PASSES = {
    "W1024a": (1024, "animated"),
    "W64a": (64, "animated"),
    "W16a": (16, "animated"),
    "W16f": (16, "fixed"),
    "W4a": (4, "animated"),
    "W4f": (4, "fixed"),
    "T0": (16, "fixed"),
    "T1": (16, "fixed"),
}


def render(blender: str, out: Path, scene: str, name: str) -> str:
    spp, seed = PASSES[name]
    cmd = [blender, "-b", "--factory-startup", "--python-exit-code", "3", "--python", str(SCRIPT), "--"]
    cmd += [str(out), scene, name, "--spp", str(spp), "--seed", seed]
    t = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode:
        tail = "\n".join((done.stdout + done.stderr).splitlines()[-15:])
        raise SystemExit(f"{scene}/{name}: blender exited {done.returncode}:\n{tail}")
    return f"{scene}/{name}: {time.perf_counter() - t:.0f} s"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--passes", default=",".join(PASSES))
    ap.add_argument("--blender", default="blender")
    args = ap.parse_args(argv)
    todo = [
        (scene, name)
        for name in PASSES
        if name in args.passes.split(",")
        for scene in args.scenes.split(",")
        if not (args.out / scene / name).is_dir()
    ]
    with ThreadPoolExecutor(args.jobs) as pool:
        for line in pool.map(lambda job: render(args.blender, args.out, *job), todo):
            print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
