"""Memory and time against picture size: frames in bands of rows against whole frames.

    python -m benchmarks.big_frames                       # 1080p and 4K, 6 frames each
    python -m benchmarks.big_frames --sizes 8k --frames 4 # 7680x4320 (about 9 GB for whole frames)
    python -m benchmarks.big_frames --video               # + 4K EXR -> mp4: bary-comp's part and x264's
    python -m benchmarks.big_frames --sizes "" --video --lookahead 10 20   # the video part alone
    python -m benchmarks.big_frames --json big.json

Inputs: the benchmark sequences of ``benchmarks.data`` (EXR half ZIP RGBA, T0, T1 and W) at
1920x1080, 3840x2160 and 7680x4320, made once and cached in ``benchmarks/.data``. Each job is
``bary-comp T0/ T1/ W/ -o OUT/c.####.exr`` (half ZIP, its defaults: 2 cores here) without a W
filter, with ``--preset soft`` (a Gaussian of 12 px), ``--preset pointillist`` (saturation and
blue-noise dither) and ``-w temporal`` (a Gaussian over 5 frames), run twice one after the
other: in bands (today's path) and with ``BARY_COMP_WHOLE_FRAMES=1`` (every frame whole, as
before W filters went through in bands); which of the two runs first alternates per job.
``--jobs bilateral,floyd-steinberg,flow``: chains that need the whole frame, whose weight alone
goes whole (T0, T1 and the blend in bands) against every input whole (how they went before).

Columns: whole-process wall time, CPU time (user + sys), and the peak RSS of the bary-comp
process (``benchmarks.measure``: GNU time's ``%M`` of the child, not of the harness), and the
cores other processes used meanwhile (the machine is shared: compare within a row).

``--video``: 4K EXR -> mp4 (H.264 crf 18, preset medium, yuv420p) in bands over
``--video-frames`` frames (hard links cycling over the generated ones), with x264's own
lookahead (medium: 40 frames) and with each ``--lookahead`` (``--encoder-lookahead``); beside
each, x264 alone on as many ready 4K frames (PyAV, same settings, ``benchmarks.big_frames
x264-alone``), and bary-comp's EXR -> EXR run of the same frames: bary-comp's own part.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks import data, peers  # noqa: E402
from benchmarks.measure import Run, run  # noqa: E402

SIZES = {"1080p": (1920, 1080), "4k": (3840, 2160), "8k": (7680, 4320)}
JOBS = {
    "no filter": [],
    "soft": ["--preset", "soft"],
    "pointillist": ["--preset", "pointillist"],
    "temporal": ["-w", "temporal"],
}
# Chains that need the whole frame: their weight goes whole, T0, T1 and the blend in bands (the
# whole run: every input whole, as these chains went before). Not run by default.
WHOLE_W_JOBS = {
    "bilateral": ["-w", "blur=kind=bilateral"],
    "floyd-steinberg": ["-w", "dither=method=floyd-steinberg"],
    "flow": ["-w", "temporal=motion=flow"],
}
WHOLE_ENV = "BARY_COMP_WHOLE_FRAMES"


def one(s: data.SeqSet, out: str, extra: list[str], *, whole: bool) -> Run:
    env = dict(os.environ)
    env.pop(WHOLE_ENV, None)
    if whole:
        env[WHOLE_ENV] = "1"
    outdir = Path(tempfile.mkdtemp(prefix="bary-big-"))
    try:
        target = str(outdir / ("c.mp4" if out == "mp4" else "c.####.exr"))
        argv = peers.bary_comp_argv0() + [f"{s.dir(q)}/" for q in ("T0", "T1", "W")]
        argv += ["-o", target, "--overwrite", "--quiet", *extra]
        result = run(argv, env=env)
        if not result.ok:
            print(f"FAILED ({result.rc}): {' '.join(argv)}\n{result.stderr_tail}", file=sys.stderr)
        return result
    finally:
        shutil.rmtree(outdir, ignore_errors=True)


def x264_alone(width: int, height: int, frames: int, lookahead: int | None) -> None:
    """Encode ``frames`` ready 4:2:0 frames as bary-comp's video writer does (the child process
    whose peak RSS is x264's part plus the frames and the interpreter)."""
    import av
    import numpy as np

    # Smooth diagonal ramps with some grain, moved along each frame: x264's memory is its
    # lookahead and reference frames, whatever the picture; the grain keeps it from idling.
    rng = np.random.default_rng(0)
    ramp = lambda h, w: (np.add.outer(np.arange(h) // 3, np.arange(w) // 3) % 200 + 16).astype(np.uint8)  # noqa: E731
    planes = [ramp(height, width), ramp(height // 2, width // 2), ramp(height // 2, width // 2)[::-1]]
    planes[0] = planes[0] + rng.integers(0, 4, planes[0].shape, dtype=np.uint8)
    options = {"crf": "18", "preset": "medium"}
    if lookahead is not None:
        options["rc-lookahead"] = str(lookahead)
    with tempfile.TemporaryDirectory() as tmp, av.open(os.path.join(tmp, "x.mp4"), mode="w") as container:
        stream = container.add_stream("libx264", rate=24, options=options)
        stream.width, stream.height, stream.pix_fmt = width, height, "yuv420p"
        for i in range(frames):
            frame = av.VideoFrame(width, height, "yuv420p")
            for plane, values in zip(frame.planes, planes):
                view = np.frombuffer(plane, np.uint8).reshape(-1, plane.line_size)  # type: ignore[call-overload]
                view[: values.shape[0], : values.shape[1]] = np.roll(values, 4 * i, axis=1)
            frame.pts = i
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode(None):
            container.mux(packet)


def row(size: str, job: str, bands: Run, whole: Run) -> dict:
    return {
        "size": size,
        "job": job,
        "bands_wall_s": round(bands.wall_s, 2),
        "whole_wall_s": round(whole.wall_s, 2),
        "wall_ratio": round(bands.wall_s / whole.wall_s, 3) if whole.wall_s else None,
        "bands_cpu_s": round(bands.cpu_s, 2),
        "whole_cpu_s": round(whole.cpu_s, 2),
        "bands_rss_mb": round(bands.maxrss_mb),
        "whole_rss_mb": round(whole.maxrss_mb),
        "other_cores": round(max(bands.other_cores, whole.other_cores), 2),
        "ok": bands.ok and whole.ok,
    }


def print_table(rows: list[dict]) -> None:
    print(
        "| size | job | bands wall | whole wall | bands / whole | CPU bands / whole | peak RSS bands | peak RSS whole | others (cores) |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print(
            f"| {r['size']} | {r['job']} | {r['bands_wall_s']:.2f} s | {r['whole_wall_s']:.2f} s | "
            f"{r['wall_ratio']:.2f} | {r['bands_cpu_s']:.1f} / {r['whole_cpu_s']:.1f} s | "
            f"{r['bands_rss_mb']} MB | {r['whole_rss_mb']} MB | {r['other_cores']:.2f}"
            + ("" if r["ok"] else " FAILED")
            + " |"
        )


def main(argv=None) -> int:
    if argv is None and sys.argv[1:2] == ["x264-alone"]:
        w, h, n, la = (int(x) for x in sys.argv[2:6])
        x264_alone(w, h, n, None if la < 0 else la)
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1080p,4k", help=f"comma-separated, of {', '.join(SIZES)}")
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--jobs", default=",".join(JOBS), help="comma-separated, of " + ", ".join({**JOBS, **WHOLE_W_JOBS}))
    ap.add_argument("--video", action="store_true", help="4K EXR -> mp4: bary-comp's memory apart from x264's")
    ap.add_argument("--video-frames", type=int, default=48, help="frames of the --video job (hard links)")
    ap.add_argument(
        "--lookahead", type=int, nargs="*", default=[10], help="x264 rc-lookaheads for --video beside x264's own"
    )
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    rows: list[dict] = []
    started = time.time()
    load0 = os.getloadavg()
    for i_size, size in enumerate(x for x in args.sizes.split(",") if x):
        width, height = SIZES[size]
        s = data.ensure(["exr"], width=width, height=height, frames=args.frames)["exr"]
        for i_job, job in enumerate(args.jobs.split(",")):
            bands_first = (i_size + i_job) % 2 == 0
            runs = {}
            for whole in (False, True) if bands_first else (True, False):
                runs[whole] = one(s, "exr", {**JOBS, **WHOLE_W_JOBS}[job], whole=whole)
            rows.append(row(size, job, runs[False], runs[True]))
            print_table(rows[-1:])
    video = []
    if args.video:
        width, height = SIZES["4k"]
        src = data.ensure(["exr"], width=width, height=height, frames=args.frames)["exr"]
        s = data.link_long_sequence(src, args.video_frames, distinct=args.frames)
        exr = one(s, "exr", [], whole=False)
        for lookahead in (None, *args.lookahead):
            extra = [] if lookahead is None else ["--encoder-lookahead", str(lookahead)]
            mp4 = one(s, "mp4", extra, whole=False)
            la = "-1" if lookahead is None else str(lookahead)
            alone = run(
                [
                    sys.executable,
                    "-m",
                    "benchmarks.big_frames",
                    "x264-alone",
                    str(width),
                    str(height),
                    str(args.video_frames),
                    la,
                ]
            )
            video.append(
                {
                    "frames": args.video_frames,
                    "lookahead": lookahead,
                    "mp4_wall_s": round(mp4.wall_s, 2),
                    "mp4_rss_mb": round(mp4.maxrss_mb),
                    "x264_alone_rss_mb": round(alone.maxrss_mb),
                    "x264_alone_wall_s": round(alone.wall_s, 2),
                    "exr_rss_mb": round(exr.maxrss_mb),
                    "ok": mp4.ok and alone.ok and exr.ok,
                }
            )
            print(json.dumps(video[-1]))
    print()
    print_table(rows)
    load1 = os.getloadavg()
    print(f"load average (1 min) {load0[0]:.1f} at the start, {load1[0]:.1f} at the end; {time.time() - started:.0f} s")
    if args.json:
        args.json.write_text(
            json.dumps({"rows": rows, "video": video, "load": [load0, load1], "frames": args.frames}, indent=1) + "\n"
        )
    return 0 if all(r["ok"] for r in rows) and all(v["ok"] for v in video) else 1


if __name__ == "__main__":
    raise SystemExit(main())
