"""Two checkouts of bary-comp side by side: the same renders, old tree then new tree, in turns.

    git worktree add --detach ../bary-old REV
    python -m benchmarks.trees ../bary-old [--new .] [--repeats 3]
    python -m benchmarks.trees ../bary-old --mp4 --repeats 7    # PNG -> mp4, and ffmpeg in turn

Each tree runs as ``python -m bary_comp`` from its own folder (so it imports its own code) with
this interpreter and its packages, on the 1080p EXR set of ``benchmarks.data`` (generated once).
Per job it prints the medians of wall time, CPU (user + system of the process, from
``os.wait4``: the figure to compare on a shared machine) and peak RSS, and the new/old ratios.

``--mp4``: the 1080p PNG set to H.264 instead, with bary-comp's picture and with ffmpeg's
(``--blend-space display --w-colorspace Raw``), and ffmpeg's own job (``benchmarks.peers``) run in
the same turns, so both trees get their ratio to ffmpeg from the same minutes of a shared
machine. The order of the commands rotates from one repeat to the next.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks import data, peers  # noqa: E402
from benchmarks.measure import machine_busy_s  # noqa: E402
from benchmarks.run import wait_quiet  # noqa: E402

FFPIC = ["--blend-space", "display", "--w-colorspace", "Raw"]  # the picture maskedmerge makes


def jobs(s: data.SeqSet, out: Path) -> dict[str, list[str]]:
    inputs = [f"{s.dir(seq)}/" for seq in ("T0", "T1", "W")]
    last = data.FIRST_FRAME + min(s.frames, 24) - 1
    return {
        "EXR -> EXR": inputs + ["-o", str(out / "c.####.exr")],
        "EXR -> PNG": inputs + ["-o", str(out / "c.####.png")],
        "EXR -> EXR --preset soft": inputs
        + ["-o", str(out / "c.####.exr"), "--preset", "soft", "--frames", f"{data.FIRST_FRAME}-{last}"],
    }


def video_jobs(s: data.SeqSet, out: Path) -> dict[str, list[str]]:
    inputs = [f"{s.dir(seq)}/" for seq in ("T0", "T1", "W")]
    return {
        "PNG -> mp4": inputs + ["-o", str(out / "c.mp4")],
        "PNG -> mp4, ffmpeg's picture": inputs + ["-o", str(out / "c.mp4"), *FFPIC],
    }


def run_once(tree: Path, argv: list[str]) -> tuple[float, float, float]:
    return run_command([sys.executable, "-m", "bary_comp", *argv, "--quiet", "--overwrite"], tree)


def run_command(command: list[str], cwd: Path) -> tuple[float, float, float]:
    start = time.perf_counter()
    p = subprocess.Popen(command, cwd=cwd)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{cwd}: {' '.join(command)} failed")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0


def compare_mp4(trees: dict[str, Path], repeats: int, wait_s: float) -> None:
    """Both trees' PNG -> mp4 jobs and ffmpeg's, in rotating turns; medians and ratios. Each run
    first waits up to ``wait_s`` for a quiet second, and reports the cores other processes used
    while it ran."""
    s = data.ensure(["png"], width=1920, height=1080, frames=48, seed=0)["png"]
    results: dict[tuple[str, str], list] = {}
    with tempfile.TemporaryDirectory(prefix="bary-trees-") as tmp:
        out = Path(tmp)
        ffmpeg = peers.ffmpeg(s, "mp4", out, peers.Settings())
        if ffmpeg is None:
            raise SystemExit("ffmpeg is not installed (apt-get install -y ffmpeg)")
        turns = [
            ((name, label), tree, job) for name, job in video_jobs(s, out).items() for label, tree in trees.items()
        ]
        turns.append((("ffmpeg", "ffmpeg"), None, ffmpeg.argv))
        for repeat in range(repeats):
            for key, tree, job in turns[repeat % len(turns) :] + turns[: repeat % len(turns)]:
                shutil.rmtree(out, ignore_errors=True)
                out.mkdir()
                if wait_s > 0:
                    wait_quiet(wait_s, lambda line: print(line, file=sys.stderr))
                busy = machine_busy_s()
                run = run_command(job, out) if tree is None else run_once(tree, job)
                after = machine_busy_s()
                others = float("nan") if busy is None or after is None else (after - busy - run[1]) / run[0]
                results.setdefault(key, []).append(run)
                label = " / ".join(dict.fromkeys(key))
                print(f"  {label}: {run[0]:.2f} s wall, {run[1]:.1f} s CPU, others {others:.2f} cores", file=sys.stderr)
    walls = {key: [r[0] for r in runs] for key, runs in results.items()}
    ff = statistics.median(walls[("ffmpeg", "ffmpeg")])
    ff_cpu = statistics.median(r[1] for r in results[("ffmpeg", "ffmpeg")])
    ff_runs = " / ".join(f"{w:.2f}" for w in walls[("ffmpeg", "ffmpeg")])
    print(f"ffmpeg: wall {ff:.2f} s, CPU {ff_cpu:.1f} s (runs {ff_runs})")
    print("| job | wall old / new s | x ffmpeg old / new | CPU old / new s | runs old; new (wall s) |")
    print("| --- | --- | --- | --- | --- |")
    for name in video_jobs(s, Path(".")):
        wall = [statistics.median(walls[(name, t)]) for t in trees]
        cpu = [statistics.median(r[1] for r in results[(name, t)]) for t in trees]
        runs = "; ".join(" / ".join(f"{w:.2f}" for w in walls[(name, t)]) for t in trees)
        print(
            f"| {name} | {wall[0]:.2f} / {wall[1]:.2f} | {wall[0] / ff:.2f} / {wall[1] / ff:.2f} "
            f"| {cpu[0]:.1f} / {cpu[1]:.1f} | {runs} |"
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path, help="the other checkout")
    ap.add_argument("--new", type=Path, default=Path("."), help="this checkout (default: .)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--mp4", action="store_true", help="PNG -> mp4 on both trees and ffmpeg, in turns")
    ap.add_argument("--wait-quiet", type=float, default=0.0, help="--mp4: wait up to S s for a quiet second")
    args = ap.parse_args(argv)
    trees = {"old": args.old.resolve(), "new": args.new.resolve()}
    if args.mp4:
        compare_mp4(trees, args.repeats, args.wait_quiet)
        return 0
    s = data.ensure(["exr"], width=1920, height=1080, frames=48, seed=0)["exr"]
    results: dict[tuple[str, str], list] = {}
    with tempfile.TemporaryDirectory(prefix="bary-trees-") as tmp:
        out = Path(tmp)
        for _ in range(args.repeats):
            for name, job in jobs(s, out).items():
                for label, tree in trees.items():
                    shutil.rmtree(out, ignore_errors=True)
                    results.setdefault((name, label), []).append(run_once(tree, job))
    print("| job | wall old / new s | CPU old / new s | CPU ratio | peak RSS old / new MB |")
    print("| --- | --- | --- | --- | --- |")
    for name in jobs(s, Path(".")):
        old, new = ([statistics.median(r[i] for r in results[(name, t)]) for i in range(3)] for t in trees)
        print(
            f"| {name} | {old[0]:.2f} / {new[0]:.2f} | {old[1]:.1f} / {new[1]:.1f} | {new[1] / old[1]:.2f}x "
            f"| {old[2]:.0f} / {new[2]:.0f} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
