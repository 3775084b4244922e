"""Several lights: bary-comp with K lights against the I/O floor that reads the same 2K+1 frames
and writes one, and the peak memory of K lights against one, in one interleaved run.

    python -m benchmarks.lights [--lights 4] [--repeats 3] [--frames 48] [--width 1920 --height 1080]

Data: the EXR set of ``benchmarks.data`` (half ZIP RGBA, 48 frames of 1920x1080 by default,
generated once and cached). Every light reads the set's T1 and W folders (so K lights read
2K+1 frames a frame, as the floor does); their weights then sum past 1 where W > 1/K, which is
the case ``--weights normalize`` (the default) exists for.

    bary-comp:K1   bary-comp T0/ T1/ W/ -o c.####.exr
    floor:K1       benchmarks/floor.py T0/ T1/ W/ -o c.####.exr
    bary-comp:K    bary-comp T0/ --light l1=T1/,W/ ... --light lK=T1/,W/ -o c.####.exr
    floor:K        benchmarks/floor.py T0/ T1/ W/ ... T1/ W/ -o c.####.exr

Each repeat runs the four commands back to back in that order (a shared machine's load drifts
less within a repeat than across the run); the table shows the median wall time and peak RSS
(``os.wait4``) of each and the ratios. Goals (issue 12): bary-comp:K within 1.10x of floor:K,
and the peak RSS of bary-comp:K at most twice that of bary-comp:K1.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks import data  # noqa: E402
from benchmarks.measure import machine_busy_s, median, run, warm  # noqa: E402
from benchmarks.peers import bary_comp_argv0  # noqa: E402

HERE = Path(__file__).resolve().parent


def commands(s: data.SeqSet, lights: int, outdir: Path) -> dict[str, list[str]]:
    t0, t1, w = (f"{s.dir(seq)}/" for seq in ("T0", "T1", "W"))
    out = str(outdir / "c.####.exr")
    bary = bary_comp_argv0()
    tail = ["-o", out, "--overwrite", "--quiet"]
    floor = [sys.executable, str(HERE / "floor.py")]
    many = [arg for i in range(1, lights + 1) for arg in ("--light", f"l{i}={t1},{w}")]
    return {
        "bary-comp:K1": bary + [t0, t1, w] + tail,
        "floor:K1": floor + [t0, t1, w, "-o", out, "--threads", "2"],
        f"bary-comp:K{lights}": bary + [t0] + many + tail,
        f"floor:K{lights}": floor + [t0] + [t1, w] * lights + ["-o", out, "--threads", "2"],
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lights", type=int, default=4)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--frames", type=int, default=48)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--json", type=Path, help="also write the figures to this file")
    args = ap.parse_args(argv)

    s = data.ensure(["exr"], width=args.width, height=args.height, frames=args.frames, seed=0)["exr"]
    warm(s.files())
    results: dict[str, list] = {}
    busy0 = machine_busy_s()
    with tempfile.TemporaryDirectory(prefix="bary-lights-") as tmp:
        outdir = Path(tmp)
        for repeat in range(args.repeats):
            for name, argv_ in commands(s, args.lights, outdir).items():
                shutil.rmtree(outdir, ignore_errors=True)
                outdir.mkdir()
                r = run(argv_)
                if not r.ok:
                    print(f"{name} failed (exit {r.rc}):\n{r.stderr_tail}", file=sys.stderr)
                    return 1
                results.setdefault(name, []).append(r)
                print(f"repeat {repeat + 1} {name}: {r.wall_s:.2f} s, {r.maxrss_mb:.0f} MB", file=sys.stderr)
    busy1 = machine_busy_s()

    k = f"K{args.lights}"
    wall = {name: median([r.wall_s for r in runs]) for name, runs in results.items()}
    rss = {name: median([r.maxrss_mb for r in runs]) for name, runs in results.items()}
    print(f"{s.frames} frames {s.width}x{s.height} EXR half ZIP -> EXR, {args.repeats} repeat(s), medians")
    print("| command | wall s | peak RSS MB |\n| --- | --- | --- |")
    for name in results:
        print(f"| {name} | {wall[name]:.2f} | {rss[name]:.0f} |")
    ratios = {
        f"bary-comp:{k} / floor:{k} (wall)": wall[f"bary-comp:{k}"] / wall[f"floor:{k}"],
        "bary-comp:K1 / floor:K1 (wall)": wall["bary-comp:K1"] / wall["floor:K1"],
        f"bary-comp:{k} / bary-comp:K1 (peak RSS)": rss[f"bary-comp:{k}"] / rss["bary-comp:K1"],
    }
    for what, value in ratios.items():
        print(f"{what}: {value:.2f}x")
    if busy0 is not None and busy1 is not None:
        print(f"machine CPU busy during the run: {busy1 - busy0:.0f} core-seconds")
    if args.json:
        args.json.write_text(json.dumps({"wall_s": wall, "peak_rss_mb": rss, "ratios": ratios}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
