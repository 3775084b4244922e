"""A video input job: ProRes T1 + PNG T0 and W -> mp4, bary-comp against ffmpeg.

The artist's case from After Effects: T1 is a ProRes 422 HQ file (10-bit 4:2:2, tagged BT.709,
limited range), T0 and W are PNG sequences. T1.mov is made once from the PNG T1 frames of the
benchmark data with PyAV (``prores_ks``, FFmpeg's own BT.709 limited-range conversion) and cached
beside them.

    bary-comp         bary-comp T0/ T1.mov W/ -o c.mp4 (its defaults: linear blend)
    bary-comp:ffpic   the same with --blend-space display --w-colorspace Raw: ffmpeg's picture
    ffmpeg            maskedmerge on gbrp of the three inputs, then BT.709 limited yuv420p, x264

Both encode with libx264 crf 18, preset medium, yuv420p. Run with
``python -m benchmarks.run --no-jobs --video-input``.
"""

from __future__ import annotations

import shlex
import shutil
import time
from pathlib import Path

from benchmarks import data, peers
from benchmarks.measure import dir_bytes, run

COLUMNS = ("bary-comp", "bary-comp:ffpic", "ffmpeg")


def prores_t1(s: data.SeqSet, log) -> Path:
    """T1 of the PNG set as ProRes 422 HQ (cached)."""
    import av
    import OpenImageIO as oiio

    path = s.root.parent / "prores-T1.mov"
    if path.exists():
        return path
    log(f"encoding {path.name} (ProRes 422 HQ, {s.frames} frames {s.width}x{s.height}) ...")
    tmp = path.with_suffix(".tmp.mov")
    with av.open(str(tmp), "w") as container:
        stream = container.add_stream("prores_ks", rate=peers.FPS, options={"profile": "3"})
        stream.width, stream.height, stream.pix_fmt = s.width, s.height, "yuv422p10le"
        ctx = stream.codec_context
        ctx.colorspace, ctx.color_primaries, ctx.color_trc, ctx.color_range = 1, 1, 1, 1
        first, last = s.frame_range
        for f in range(first, last + 1):
            rgb = oiio.ImageBuf(str(s.path("T1", f))).get_pixels(oiio.UINT8)
            frame = av.VideoFrame.from_ndarray(rgb, format="rgb24")
            frame = frame.reformat(format="yuv422p10le", dst_colorspace="ITU709", dst_color_range="MPEG")
            frame.colorspace, frame.color_primaries, frame.color_trc, frame.color_range = 1, 1, 1, 1
            frame.pts = f - first
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode(None):
            container.mux(packet)
    tmp.replace(path)
    return path


def command(column: str, s: data.SeqSet, mov: Path, outdir: Path) -> list[str]:
    out = str(outdir / "c.mp4")
    if column.startswith("bary-comp"):
        argv = peers.bary_comp_argv0() + [f"{s.dir('T0')}/", str(mov), f"{s.dir('W')}/", "-o", out, "--overwrite", "-q"]
        return argv + (["--blend-space", "display", "--w-colorspace", "Raw"] if column.endswith(":ffpic") else [])
    exe = shutil.which("ffmpeg")
    start = ["-start_number", str(s.frame_range[0]), "-framerate", str(peers.FPS)]
    graph = (
        "[0]format=gbrp[a];[1]format=gbrp[b];[2]format=gbrp[m];[a][b][m]maskedmerge,"
        "scale=out_color_matrix=bt709:out_range=tv,format=yuv420p"
    )
    return [
        exe,
        "-hide_banner",
        "-nostdin",
        "-loglevel",
        "error",
        "-y",
        *start,
        "-i",
        s.printf("T0"),
        "-i",
        str(mov),
        *start,
        "-i",
        s.printf("W"),
        "-filter_complex",
        graph,
        "-c:v",
        "libx264",
        "-crf",
        peers.X264["crf"],
        "-preset",
        peers.X264["preset"],
        "-pix_fmt",
        "yuv420p",
        "-colorspace",
        "bt709",
        out,
    ]


def run_video_input(args, work: Path, log) -> dict:
    from benchmarks.run import summarise

    sets = data.ensure(
        ["png"], width=args.width, height=args.height, frames=args.frames, seed=args.seed, root=args.data, log=log
    )
    s = sets["png"]
    mov = prores_t1(s, log)
    columns = [c for c in COLUMNS if c != "ffmpeg" or shutil.which("ffmpeg")]
    results = {c: {"runs": []} for c in columns}
    for r in range(args.repeats):
        k = r % len(columns)  # rotate who goes first
        for column in columns[k:] + columns[:k]:
            outdir = work / f"video-{column.replace(':', '_')}"
            shutil.rmtree(outdir, ignore_errors=True)
            outdir.mkdir(parents=True)
            argv = command(column, s, mov, outdir)
            results[column]["cmd"] = shlex.join(argv)
            res = run(argv, tree_rss=args.tree_rss, timeout_s=args.timeout)
            res.output_bytes = dir_bytes(outdir)
            shutil.rmtree(outdir, ignore_errors=True)
            results[column]["runs"].append(res.as_dict())
            log(
                f"  [{r + 1}/{args.repeats}] prores+png-mp4 {column:<16} {res.wall_s:7.2f} s  "
                + ("ok" if res.ok else f"FAILED rc={res.rc}: {res.stderr_tail.strip()[-300:]}")
            )
    for slot in results.values():
        summarise(slot, s.frames)
    ref = (results.get("ffmpeg") or {}).get("median")
    log(
        f"\nprores+png-mp4: {s.frames} frames {s.width}x{s.height}, median of {args.repeats} "
        f"({time.strftime('%Y-%m-%d')})"
    )
    log(
        f"  {'tool':<16} {'wall s':>8} {'fps':>7} {'cpu s':>8} {'maxRSS MB':>9} {'out MB':>8} {'x ffmpeg':>8} {'others':>6}"
    )
    for column, slot in results.items():
        m = slot.get("median")
        if not m:
            log(f"  {column:<16} failed")
            continue
        ratio = m["wall_s"] / ref["wall_s"] if ref and ref["wall_s"] > 0 else None
        log(
            f"  {column:<16} {m['wall_s']:8.2f} {m['fps']:7.2f} {m['cpu_s']:8.2f} {m['maxrss_mb']:9.0f} "
            f"{m['output_mb']:8.1f} {'-' if ratio is None else format(ratio, '8.2f'):>8} {m['other_cores']:6.2f}"
        )
        slot["x_ffmpeg"] = ratio
    return results
