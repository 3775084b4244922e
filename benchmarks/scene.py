"""The scene stage: bary-comp's own time around Blender's renders, and a look change against the
composite alone.

    python -m benchmarks.scene [--blender-python PATH | --blender PATH] [--resolution 1280x720]
        [--frames 1-24] [--samples 16] [--w-samples 64] [--repeats 3] [--json out.json]

Scene: the sample's proxy scene (``sample_sequences/scene/still-life.blend``, its two paintings).

1. **Cold**: ``bary-comp scene SCENE --t0-painting .. --t1-painting .. --passes P -o c.mp4`` with
   an empty cache (the passes at 16 spp, W at 64 spp, 24 frames at 1280x720, an H.264 video).
   *render* is the sum of the frames' render times as Blender measured them (its ``frame``
   events); everything else of the command's wall time is bary-comp's own and Blender's around
   the renders: Python and Blender starting, the scene read and described, the passes set up,
   frames moved and linked, shot.toml, the composite. Goal (issue 21): at most 5% of *render*.
2. **Look change**: alternately, ``bary-comp scene ... -o look.mp4 -w CHAIN`` (the same scene,
   every pass in the cache: no Blender renders, none starts) and the composite alone,
   ``bary-comp render P/shot.toml -o alone.mp4 -w CHAIN``; the medians of ``--repeats`` runs each.
   Goal: the first no slower than the second (within the machine's noise).

bary-comp runs as ``python -m bary_comp`` from this checkout (``PYTHONPATH``); Blender is
``--blender-python`` (default: the environment ``bary-comp scene --setup`` made), or ``--blender``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.measure import machine_busy_s, median  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
SAMPLE = REPO / "sample_sequences" / "scene"
LOOK = "saturation=factor=1.3,blur=sigma_px=1.5"


def timed(argv: list[str], env: dict[str, str]) -> tuple[float, float | None, dict | None]:
    """Wall seconds, the cores others used meanwhile, and the --json summary of one command."""
    busy0 = machine_busy_s()
    start = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, env=env, cwd=REPO)
    wall = time.perf_counter() - start
    busy1 = machine_busy_s()
    if done.returncode != 0:
        raise SystemExit(f"benchmarks.scene: {' '.join(argv)} failed ({done.returncode}):\n{done.stderr[-3000:]}")
    try:
        summary = json.loads(done.stdout) if done.stdout.strip() else None
    except ValueError:
        summary = None
    cores = None
    if busy0 is not None and busy1 is not None:
        cores = max(0.0, (busy1 - busy0) / wall)  # the whole machine's, this command's included
    return wall, cores, summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--blender-python")
    parser.add_argument("--blender")
    parser.add_argument("--resolution", default="1280x720")
    parser.add_argument("--frames", default="1-24")
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--w-samples", type=int, default=64)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", dest="json_path")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bary-scene-bench-"))
    # compiled modules kept (beside the work folder, not in the tree), as an installed bary-comp has them
    env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONPYCACHEPREFIX": str(work / "pycache")}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    bary = [sys.executable, "-m", "bary_comp"]
    blender = ["--blender", args.blender] if args.blender else []
    if args.blender_python:
        blender = ["--blender-python", args.blender_python]
    scene = [
        *bary,
        "scene",
        str(SAMPLE / "still-life.blend"),
        "--t0-painting",
        str(SAMPLE / "shadow.png"),
        "--t1-painting",
        str(SAMPLE / "lit.png"),
        "--cache",
        str(work / "cache"),
        "--passes",
        str(work / "passes"),
        "--resolution",
        args.resolution,
        "--frames",
        args.frames,
        "--samples",
        str(args.samples),
        "--w-samples",
        str(args.w_samples),
        *blender,
        "-q",
        "--json",
    ]
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(REPO / "bary_comp")], env=env, check=True)
    wall, cores, summary = timed([*scene, "-o", str(work / "c.mp4")], env)
    assert summary is not None
    stage, comp = summary["scene"], summary["composite"]
    render = stage["render_seconds"]
    around = wall - render
    cold = {
        "wall_s": wall,
        "render_s": render,
        "around_s": around,
        "around_pct": 100 * around / render,
        "blender_outside_frames_s": stage["blender_seconds"] - render,
        "describe_s": stage["describe_seconds"],
        "stage_around_blender_s": stage["seconds"] - stage["blender_seconds"],
        "composite_s": comp["seconds"],
        "rest_s": wall - stage["seconds"] - stage["describe_seconds"] - comp["seconds"],
        "rendered": stage["rendered"],
        "blender_runs": stage["blender_runs"],
        "machine_cores": cores,
    }
    looks, alone = [], []
    for i in range(args.repeats):
        out = ["-o", str(work / "look.mp4"), "--overwrite", "-w", LOOK]
        w, c, s = timed([*scene, *out], env)
        assert s is not None and s["scene"]["rendered"] == {}, s
        looks.append((w, c))
        render_alone = [*bary, "render", str(work / "passes" / "shot.toml"), "-o", str(work / "alone.mp4")]
        w2, c2, _ = timed([*render_alone, "--overwrite", "-w", LOOK, "-q"], env)
        alone.append((w2, c2))
        print(f"  repeat {i + 1}: look change {w:.2f} s, composite alone {w2:.2f} s", file=sys.stderr)
    look_s, alone_s = median([w for w, _ in looks]), median([w for w, _ in alone])
    result = {
        "scene": str(SAMPLE / "still-life.blend"),
        "resolution": args.resolution,
        "frames": args.frames,
        "samples": args.samples,
        "w_samples": args.w_samples,
        "cold": cold,
        "look_change_s": look_s,
        "composite_alone_s": alone_s,
        "look_over_alone": look_s / alone_s,
        "look_runs": looks,
        "alone_runs": alone,
    }
    print(
        f"cold run: {wall:.1f} s wall, {render:.1f} s rendering frames ({stage['rendered']}), "
        f"{around:.1f} s around them = {cold['around_pct']:.1f}% of the render (goal <= 5%)\n"
        f"  of which Blender outside the frames {cold['blender_outside_frames_s']:.1f} s "
        f"({stage['blender_runs']} renders' start-up, scene loading, set-up, writes), describe "
        f"{cold['describe_s']:.1f} s, the stage's own {cold['stage_around_blender_s']:.1f} s, "
        f"composite {comp['seconds']:.1f} s, "
        f"Python start and the rest {cold['rest_s']:.1f} s; machine busy {cores or 0:.2f} cores\n"
        f"look change: {look_s:.2f} s against the composite alone {alone_s:.2f} s "
        f"(x{look_s / alone_s:.3f}, medians of {args.repeats})"
    )
    if args.json_path:
        Path(args.json_path).write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    print(f"(work folder: {work})", file=sys.stderr)


if __name__ == "__main__":
    main()
