"""Two checkouts of bary-comp side by side: the same renders, old tree then new tree, in turns.

    git worktree add --detach ../bary-old REV
    python -m benchmarks.trees ../bary-old [--new .] [--repeats 3]

Each tree runs as ``python -m bary_comp`` from its own folder (so it imports its own code) with
this interpreter and its packages, on the 1080p EXR set of ``benchmarks.data`` (generated once).
Per job it prints the medians of wall time, CPU (user + system of the process, from
``os.wait4``: the figure to compare on a shared machine) and peak RSS, and the new/old ratios.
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

from benchmarks import data  # noqa: E402


def jobs(s: data.SeqSet, out: Path) -> dict[str, list[str]]:
    inputs = [f"{s.dir(seq)}/" for seq in ("T0", "T1", "W")]
    last = data.FIRST_FRAME + min(s.frames, 24) - 1
    return {
        "EXR -> EXR": inputs + ["-o", str(out / "c.####.exr")],
        "EXR -> PNG": inputs + ["-o", str(out / "c.####.png")],
        "EXR -> EXR --preset soft": inputs
        + ["-o", str(out / "c.####.exr"), "--preset", "soft", "--frames", f"{data.FIRST_FRAME}-{last}"],
    }


def run_once(tree: Path, argv: list[str]) -> tuple[float, float, float]:
    start = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-m", "bary_comp", *argv, "--quiet", "--overwrite"], cwd=tree)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{tree}: bary-comp {' '.join(argv)} failed")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old", type=Path, help="the other checkout")
    ap.add_argument("--new", type=Path, default=Path("."), help="this checkout (default: .)")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    s = data.ensure(["exr"], width=1920, height=1080, frames=48, seed=0)["exr"]
    trees = {"old": args.old.resolve(), "new": args.new.resolve()}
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
