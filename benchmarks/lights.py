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

``--groups``: K light groups in one multilayer EXR (``--w-layers 'RGBA_*'``: one half ZIP file
a frame holding K RGB layers, made once from the set's W) against the same weights as K
separate files (``--light``) and against one light; each light's painting is a folder of its
own (a link to the set's T1), so only W is shared. The file several lights name is decoded once
a frame; ``--old TREE`` adds the light groups through another checkout (one that decodes it
once per light), run as ``python -m bary_comp`` from that folder.

    one light      bary-comp T0/ T1_l1/ W_l1/ -o c.####.exr
    K files        bary-comp T0/ --light l1=T1_l1/,W_l1/ ... -o c.####.exr
    K groups       bary-comp T0/ Wml/ --w-layers 'RGBA_*' --paintings 'T1_{light}/' -o c.####.exr
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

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


def group_inputs(s: data.SeqSet, lights: int) -> Path:
    """Beside the set: ``Wml/`` (K RGB layers ``RGBA_l<i>`` of one half ZIP EXR a frame), the same
    weights as ``W_l<i>/`` (one RGB file each), and ``T1_l<i>/`` links to the set's T1; made once."""
    import OpenImageIO as oiio

    root = s.root.parent / f"groups-{s.fmt}-K{lights}"
    if (root / ".complete").exists():
        return root
    names = [f"l{i}" for i in range(1, lights + 1)]
    for name in names:
        (root / f"W_{name}").mkdir(parents=True, exist_ok=True)
        link = root / f"T1_{name}"
        if not link.exists():
            link.symlink_to(s.dir("T1").resolve(), target_is_directory=True)
    (root / "Wml").mkdir(exist_ok=True)

    def write(path: Path, pixels: np.ndarray, channels: list[str]) -> None:
        spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], oiio.HALF)
        spec.channelnames = tuple(channels)
        spec.attribute("compression", "zip")
        out = oiio.ImageOutput.create(str(path))
        assert out is not None and out.open(str(path), spec), oiio.geterror()
        assert out.write_image(np.ascontiguousarray(pixels)) and out.close(), out.geterror()

    for frame in range(data.FIRST_FRAME, data.FIRST_FRAME + s.frames):
        buf = oiio.ImageBuf(str(s.path("W", frame)))
        w = np.asarray(buf.get_pixels(oiio.FLOAT))[:, :, :3]
        layers = [np.clip(w * np.float32(0.4 + 0.2 * i), 0, 1) for i in range(lights)]  # a weight per light
        for name, layer in zip(names, layers):
            write(root / f"W_{name}" / f"w.{frame:04d}.exr", layer, ["R", "G", "B"])
        channels = [f"RGBA_{name}.{c}" for name in names for c in "RGB"]
        write(root / "Wml" / f"w.{frame:04d}.exr", np.concatenate(layers, axis=2), channels)
    (root / ".complete").touch()
    return root


def group_commands(s: data.SeqSet, lights: int, root: Path, outdir: Path, old: Path | None) -> dict:
    """(argv, cwd, env) of each command of ``--groups``."""
    t0, out = f"{s.dir('T0')}/", str(outdir / "c.####.exr")
    tail = ["-o", out, "--overwrite", "--quiet"]
    bary = bary_comp_argv0()
    many = [arg for i in range(1, lights + 1) for arg in ("--light", f"l{i}={root}/T1_l{i}/,{root}/W_l{i}/")]
    groups = [t0, f"{root}/Wml/", "--w-layers", "RGBA_*", "--paintings", f"{root}/T1_{{light}}/"]
    found = {
        "one light": (bary + [t0, f"{root}/T1_l1/", f"{root}/W_l1/"] + tail, None, None),
        f"K{lights} files": (bary + [t0] + many + tail, None, None),
        f"K{lights} groups": (bary + groups + tail, None, None),
    }
    if old is not None:
        env = {**os.environ, "PYTHONPATH": str(old)}
        found[f"K{lights} groups (old tree)"] = ([sys.executable, "-m", "bary_comp"] + groups + tail, old, env)
    return found


def main_groups(s: data.SeqSet, args) -> int:
    root = group_inputs(s, args.lights)
    warm(s.files() + sorted(root.rglob("*.exr")))
    results: dict[str, list] = {}
    with tempfile.TemporaryDirectory(prefix="bary-groups-") as tmp:
        outdir = Path(tmp)
        for repeat in range(args.repeats):
            for name, (argv_, cwd, env) in group_commands(s, args.lights, root, outdir, args.old).items():
                shutil.rmtree(outdir, ignore_errors=True)
                outdir.mkdir()
                r = run(argv_, cwd=cwd, env=env)
                if not r.ok:
                    print(f"{name} failed (exit {r.rc}):\n{r.stderr_tail}", file=sys.stderr)
                    return 1
                results.setdefault(name, []).append(r)
                print(f"repeat {repeat + 1} {name}: {r.wall_s:.2f} s, {r.cpu_s:.2f} s CPU", file=sys.stderr)
    print(f"{s.frames} frames {s.width}x{s.height}, W as half ZIP, {args.repeats} repeat(s), medians")
    print("| command | wall s | CPU s | peak RSS MB |\n| --- | --- | --- | --- |")
    cpu = {name: median([r.cpu_s for r in runs]) for name, runs in results.items()}
    for name, runs in results.items():
        wall, rss = median([r.wall_s for r in runs]), median([r.maxrss_mb for r in runs])
        print(f"| {name} | {wall:.2f} | {cpu[name]:.2f} | {rss:.0f} |")
    k = f"K{args.lights}"
    for name in results:
        if name != "one light":
            print(f"{name} / one light (CPU): {cpu[name] / cpu['one light']:.2f}x")
    print(f"{k} groups / {k} files (CPU): {cpu[f'{k} groups'] / cpu[f'{k} files']:.2f}x")
    if args.json:
        args.json.write_text(json.dumps({"cpu_s": cpu}, indent=2) + "\n")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lights", type=int, default=4)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--frames", type=int, default=48)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--groups", action="store_true", help="light groups of one multilayer W (see above)")
    ap.add_argument("--old", type=Path, help="with --groups: also the light groups through this checkout")
    ap.add_argument("--json", type=Path, help="also write the figures to this file")
    args = ap.parse_args(argv)

    s = data.ensure(["exr"], width=args.width, height=args.height, frames=args.frames, seed=0)["exr"]
    if args.groups:
        return main_groups(s, args)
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
