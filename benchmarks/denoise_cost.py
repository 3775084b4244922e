"""Cost of each denoiser per 1080p frame, and the memory of a render against its length.

    python -m benchmarks.denoise_cost [--repeats 3] [--width 1920 --height 1080] [--only NAME,...]
                                      [--memory] [--json cost.json]

The frame: a Cycles W of the benchmark set (``stilllife/W16a`` frame 3, 160x90, from
``python -m benchmarks.denoise_data``) tiled to 1920x1080, so that the filters see a path
tracer's noise and edges; its albedo and normal passes tiled the same way for OIDN with passes
(written to a temporary multilayer EXR, read as the filter reads them). Each chain runs as the
pipeline runs it (its guides; a temporal filter gets two neighbours each side, other frames of
the set tiled alike): one warm-up call, then ``--repeats`` calls; the figures are the fastest
wall time and the CPU time of that call (all threads of the process: OIDN and OpenCV use every
core). The machine is shared, so wall times vary; CPU seconds vary less.

``--memory``: peak RSS of ``bary-comp`` rendering 10 and 40 frames (160x90, the set's stilllife
frames repeated) and 12 and 36 frames (1920x1080, tiled from them) with ``-w denoise`` and
``-w denoise,denoise_temporal``, each in its own process.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.denoise_set import DATA, read_frames

CHAINS = {
    "oidn high (the default)": "denoise",
    "oidn balanced": "denoise=quality=balanced",
    "oidn fast": "denoise=quality=fast",
    "oidn high, albedo + normal": "denoise=albedo={aux}:normal={aux}",
    "oidn fast, albedo + normal": "denoise=quality=fast:albedo={aux}:normal={aux}",
    "bilateral": "denoise=method=bilateral",
    "guided": "denoise=method=guided",
    "nlmeans": "denoise=method=nlmeans",
    "tv": "denoise=method=tv",
    "wavelet": "denoise=method=wavelet",
    "denoise_temporal (alone)": "denoise_temporal",
    "denoise_temporal after oidn (its own part)": "denoise_temporal",
    "gaussian 0.7 px (for scale)": "blur=sigma_px=0.7",
}


def tiled(x: np.ndarray, width: int, height: int) -> np.ndarray:
    reps = (-(-height // x.shape[0]), -(-width // x.shape[1]), 1)
    return np.ascontiguousarray(np.tile(x, reps)[:height, :width], dtype=np.float32)


def cpu_seconds() -> float:
    return time.process_time()


def measure(
    text: str, ws: list, t0: np.ndarray, t1: np.ndarray, repeats: int, raws: list | None = None
) -> tuple[float, float]:
    """``raws``: the raw Ws of the frames ``ws`` (the pipeline's ``w`` guides), when ``ws`` are
    their output of other filters."""
    from bary_comp import filters
    from bary_comp.filters import FrameContext

    chain = filters.parse(text)
    w = ws[2]
    raws = raws or ws
    ctx = FrameContext(
        frame=1,
        guides={"t0": t0, "t1": t1, "w": raws[2]},
        neighbours={o: ws[2 + o] for o in range(-2, 3)},
        neighbour_guides={o: {"t0": t0, "t1": t1, "w": raws[2 + o]} for o in range(-2, 3)},
    )
    chain(w, ctx)  # warm-up: imports, OIDN's device and filter, first-use caches
    best = (float("inf"), float("inf"))
    for _ in range(repeats):
        c, t = cpu_seconds(), time.perf_counter()
        chain(w, ctx)
        best = min(best, (time.perf_counter() - t, cpu_seconds() - c))
    return best


def write_exr(path: Path, pixels: np.ndarray, channels: tuple[str, ...] = ("R", "G", "B")) -> None:
    import OpenImageIO as oiio

    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], oiio.HALF)
    spec.channelnames = channels
    spec.attribute("compression", "zip")
    path.parent.mkdir(parents=True, exist_ok=True)
    out = oiio.ImageOutput.create(str(path))
    if out is None or not out.open(str(path), spec) or not out.write_image(pixels):
        raise SystemExit(f"{path}: cannot write: {oiio.geterror()}")
    out.close()


def write_passes(path: Path, albedo: np.ndarray, normal: np.ndarray) -> None:
    names = tuple(f"ViewLayer.Denoising Albedo.{c}" for c in "RGB")
    write_exr(
        path, np.concatenate([albedo, normal], axis=2), names + tuple(f"ViewLayer.Denoising Normal.{c}" for c in "XYZ")
    )


def peak_rss_mb(args: list[str]) -> float:
    """Peak RSS (MB) of one bary-comp process: its VmHWM (ru_maxrss would count the parent's
    pages, which survive the exec)."""
    code = (
        "import sys\nfrom bary_comp.cli import main\n"
        "try:\n    main(sys.argv[1:])\nexcept SystemExit as exc:\n    assert exc.code in (0, None), exc.code\n"
        "print(next(int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM')) / 1024)"
    )
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parent.parent))
    done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env)
    if done.returncode:
        raise SystemExit(done.stderr[-2000:])
    return float(done.stdout.strip().splitlines()[-1])


def memory(tmp: Path, sizes: tuple[tuple[int, int], ...] = ((160, 90), (1920, 1080))) -> list[dict]:
    scene = DATA / "stilllife"
    rows = []
    for width, height in sizes:
        root = tmp / f"{width}x{height}"
        count = 40 if width <= 640 else 36
        for label, name in (("T0", "t0"), ("T1", "t1"), ("W16a", "w")):
            frames = [tiled(x, width, height) for x in read_frames(scene / label)]
            for f in range(1, count + 1):
                write_exr(root / name / f"{name}.{f:04d}.exr", frames[(f - 1) % len(frames)])
        for chain in ("denoise", "denoise,denoise_temporal"):
            for last in (count // 4 if width <= 640 else count // 3, count):
                out = root / f"out{last}"
                args = [str(root / "t0"), str(root / "t1"), str(root / "w"), "-o", str(out / "c.####.exr"), "-q"]
                args += ["-w", chain, "--frames", f"1-{last}", "--overwrite"]
                rows.append(
                    {"size": f"{width}x{height}", "chain": chain, "frames": last, "peak_rss_mb": peak_rss_mb(args)}
                )
                print(
                    f"{width}x{height} {chain:<28} {last:3d} frames: peak RSS {rows[-1]['peak_rss_mb']:.0f} MB",
                    flush=True,
                )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--only", default="", help="names of CHAINS, comma-separated")
    ap.add_argument("--memory", action="store_true")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    scene = DATA / "stilllife"
    ws_small = read_frames(scene / "W16a")
    ws = [tiled(x, args.width, args.height) for x in ws_small[:5]]
    t0 = tiled(read_frames(scene / "T0")[2], args.width, args.height)
    t1 = tiled(read_frames(scene / "T1")[2], args.width, args.height)
    albedo = tiled(read_frames(scene / "W16a", "Denoising Albedo")[2], args.width, args.height)
    normal = tiled(read_frames(scene / "W16a", "Denoising Normal")[2], args.width, args.height)
    rows: list[dict] = []
    print(f"{args.width}x{args.height}, {os.cpu_count()} cores; load {os.getloadavg()[0]:.1f}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        aux = Path(tmp) / "w.exr"
        write_passes(aux, albedo, normal)
        names = [n for n in CHAINS if not args.only or n in args.only.split(",")]
        for name in names:
            text = CHAINS[name].format(aux=aux)
            frames = ws
            if "after oidn" in name:  # its neighbours as the chain denoise,denoise_temporal gives them
                from bary_comp import filters

                frames = [filters.Denoise()(x) for x in ws]
            wall, cpu = measure(text, frames, t0, t1, args.repeats, raws=ws)
            rows.append({"method": name, "chain": CHAINS[name], "wall_s": wall, "cpu_s": cpu})
            print(f"{name:<46} wall {wall:6.2f} s   cpu {cpu:6.2f} s", flush=True)
        if args.memory:
            rows += memory(Path(tmp))
    rows.append({"ru_maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024})
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
