"""bary-comp benchmarks: the tool against an I/O floor and two peers, side by side.

    python -m benchmarks.run                       # 48 frames 1920x1080, all jobs, 3 repeats
    python -m benchmarks.run --quick               # smoke run: 640x360, 8 frames, 1 repeat
    python -m benchmarks.run --only exr-exr,png-png --tools bary-comp,floor --repeats 5
    python -m benchmarks.run --memory              # peak RSS on 50 vs 1000 frames (hard links)
    python -m benchmarks.run --no-jobs --filters   # each preset's cost on EXR -> EXR, whole process
    python -m benchmarks.run --kernels             # + blend kernel / W filter micro-benchmarks
    python -m benchmarks.run --json results.json
    python -m benchmarks.run --same-picture        # + bary-comp making ffmpeg's picture (PNG in)
    python -m benchmarks.run --no-jobs --video-input   # ProRes T1 + PNG T0/W -> mp4 against ffmpeg

See benchmarks/README.md for what each column means.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import shlex
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

if __package__ in (None, ""):  # `python benchmarks/run.py`
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks import data, peers  # noqa: E402
from benchmarks.measure import dir_bytes, machine_busy_s, median, run, warm  # noqa: E402

SAME_PICTURE = "bary-comp:ffpic"


@dataclass
class Variant:
    """A column of the comparison: a tool with its settings."""

    label: str
    tool: str
    settings: peers.Settings
    extra: list[str] = field(default_factory=list)  # appended to bary-comp's argv


def variants(args) -> list[Variant]:
    base = peers.Settings(
        png_level=args.png_level,
        png_filter=args.png_filter,
        jobs=args.jobs,
        bary_args=shlex.split(args.bary_args),
        threads=args.floor_threads,
    )
    out = [Variant(t, t, base) for t in args.tools.split(",")]
    if args.png_alt_level is not None:  # another zlib level for every tool (only *-png jobs)
        z = args.png_alt_level
        out += [Variant(f"{v.tool}:z{z}", v.tool, replace(v.settings, png_level=z)) for v in list(out)]
    if args.same_picture:
        # maskedmerge's picture: PNG values blended as stored, W's codes as plain numbers. The
        # encoder's work depends on the picture, so this column compares the tools on one job.
        out.append(Variant(SAME_PICTURE, "bary-comp", base, ["--blend-space", "display", "--w-colorspace", "Raw"]))
    for j in [int(x) for x in args.bary_jobs.split(",") if x]:
        out.append(Variant(f"bary-comp:j{j}", "bary-comp", replace(base, jobs=j)))
    if args.scheduler:
        # Dask hook: the same bary-comp run, on a distributed scheduler instead of locally.
        if not (importlib.util.find_spec("dask") and importlib.util.find_spec("distributed")):
            print("note: --scheduler given but dask/distributed are not installed; skipping the dask column")
        else:
            out.append(Variant("bary-comp:dask", "bary-comp", base, ["--scheduler", args.scheduler]))
    return out


def build(v: Variant, s: data.SeqSet, out: str, outdir: Path) -> peers.Cmd | None:
    cmd = peers.build(v.tool, s, out, outdir, v.settings)
    if cmd is not None and v.extra:
        cmd.argv += v.extra
    return cmd


# --------------------------------------------------------------------------------------------
# jobs


def wait_quiet(max_s: float, log, threshold: float = 0.25) -> float:
    """Wait (up to max_s) for a second in which other processes use < threshold cores."""
    t_end = time.monotonic() + max_s
    while True:
        b0, t0 = machine_busy_s(), time.monotonic()
        time.sleep(1.0)
        b1, t1 = machine_busy_s(), time.monotonic()
        if b0 is None or b1 is None:
            return 0.0
        cores = (b1 - b0) / (t1 - t0)
        if cores < threshold or t1 >= t_end:
            if cores >= threshold:
                log(f"    machine still busy ({cores:.2f} cores used by others); running anyway")
            return cores


def run_jobs(args, sets, vs, work: Path, log) -> dict:
    jobs = args.only.split(",")
    results: dict = {j: {v.label: {"runs": []} for v in vs} for j in jobs}  # table order = column order
    # one warm-up read of every input, so that every timed run sees a warm page cache
    t = time.perf_counter()
    n = warm(f for i in {peers.split_job(j)[0] for j in jobs} for f in sets[i].files())
    log(f"warm-up read: {n / 2**20:.0f} MiB in {time.perf_counter() - t:.1f} s")
    for r in range(args.repeats):
        for job in jobs:
            i, o = peers.split_job(job)
            k = (r + jobs.index(job)) % len(vs)  # rotate who goes first
            for v in vs[k:] + vs[:k]:
                if ":z" in v.label and o != "png":
                    continue  # the zlib-level variants only differ for PNG output
                if v.label == SAME_PICTURE and not i.startswith("png"):
                    continue  # from EXR, ffmpeg's blend is already bary-comp's (linear, W as stored)
                outdir = work / f"out-{v.label.replace(':', '_')}-{job}"
                shutil.rmtree(outdir, ignore_errors=True)
                outdir.mkdir(parents=True)
                cmd = build(v, sets[i], o, outdir)
                slot = results[job][v.label]
                if cmd is None:
                    slot["na"] = peers.why_not(v.tool, o)
                    continue
                slot["cmd"] = shlex.join(cmd.argv)
                if args.wait_quiet > 0:
                    wait_quiet(args.wait_quiet, log)
                if cmd.note:
                    slot["note"] = cmd.note
                res = run(cmd.argv, tree_rss=args.tree_rss, timeout_s=args.timeout)
                res.output_bytes = dir_bytes(outdir)
                shutil.rmtree(outdir, ignore_errors=True)
                slot["runs"].append(res.as_dict())
                status = "ok" if res.ok else f"FAILED rc={res.rc}"
                busy = f"  (other processes used {res.other_cores:.2f} cores meanwhile)" if res.busy else ""
                log(f"  [{r + 1}/{args.repeats}] {job:<11} {v.label:<16} {res.wall_s:7.2f} s  {status}{busy}")
                if not res.ok:
                    log("    " + res.stderr_tail.strip().replace("\n", "\n    ")[-600:])
    for job, by_tool in results.items():
        for label in [k for k, sl in by_tool.items() if not sl["runs"] and "na" not in sl]:
            del by_tool[label]  # e.g. a :zN column of a non-PNG job, :ffpic of an EXR job
        for slot in by_tool.values():
            summarise(slot, sets[peers.split_job(job)[0]].frames)
        for label, slot in by_tool.items():
            suffix = label[label.index(":z") :] if ":z" in label else ""  # :zN against :zN
            for ref in ("floor", "ffmpeg"):
                m, b = slot.get("median"), (by_tool.get(ref + suffix) or {}).get("median")
                slot[f"x_{ref}"] = m["wall_s"] / b["wall_s"] if m and b and b["wall_s"] > 0 else None
    return results


def summarise(slot: dict, frames: int) -> None:
    runs = [r for r in slot.get("runs", []) if r["rc"] == 0]
    slot["ok"] = bool(runs) and len(runs) == len(slot.get("runs", []))
    if not runs:
        slot["median"] = None
        return
    med = {k: median([r[k] for r in runs]) for k in ("wall_s", "user_s", "sys_s", "cpu_s", "maxrss_mb")}
    trees = [r["tree_rss_mb"] for r in runs if r.get("tree_rss_mb") is not None]
    med["tree_rss_mb"] = max(trees) if trees else None
    med["output_mb"] = median([r["output_bytes"] for r in runs]) / 2**20
    med["fps"] = frames / med["wall_s"] if med["wall_s"] > 0 else None
    med["other_cores"] = max(r.get("other_cores") or 0.0 for r in runs)  # worst repeat
    slot["median"] = med


def fmt(x, spec):
    return "-" if x is None else format(x, spec)


def print_tables(results, sets, args, log) -> None:
    log("\n(others: the most cores other processes used during any repeat; ! > 0.25 means a noisy machine)")
    for job, by_tool in results.items():
        s = sets[peers.split_job(job)[0]]
        log(f"\n{job}: {s.frames} frames {s.width}x{s.height}, median of {args.repeats}")
        head = f"  {'tool':<16} {'wall s':>8} {'fps':>7} {'cpu s':>8} {'cpu/wall':>8} {'maxRSS MB':>9}"
        head += f" {'treeRSS':>8}" if args.tree_rss else ""
        head += f" {'out MB':>8} {'x floor':>8} {'x ffmpeg':>8} {'others':>6}"
        log(head)
        for label, slot in by_tool.items():
            if "na" in slot and not slot.get("runs"):
                log(f"  {label:<16} {slot['na']}")
                continue
            m = slot.get("median")
            if not m:
                tail = (
                    (slot["runs"][-1]["stderr_tail"].strip().splitlines() or ["(no stderr)"])[-1]
                    if slot.get("runs")
                    else ""
                )
                log(f"  {label:<16} failed: {tail[:110]}")
                continue
            row = f"  {label:<16} {m['wall_s']:8.2f} {fmt(m['fps'], '7.2f')} {m['cpu_s']:8.2f}"
            row += f" {m['cpu_s'] / m['wall_s']:8.2f} {m['maxrss_mb']:9.0f}"
            row += f" {fmt(m['tree_rss_mb'], '8.0f')}" if args.tree_rss else ""
            row += f" {m['output_mb']:8.1f} {fmt(slot['x_floor'], '8.2f')} {fmt(slot['x_ffmpeg'], '8.2f')}"
            row += f" {m['other_cores']:6.2f}" + (" !" if m["other_cores"] > 0.25 else "")
            row += "" if slot["ok"] else "  (some repeats failed)"
            log(row)


# --------------------------------------------------------------------------------------------
# W filter cost


def filter_chains() -> list[tuple[str, list[str]]]:
    from bary_comp.filters import PRESETS

    chains = [("baseline", [])] + [(f"--preset {name}", ["--preset", name]) for name in PRESETS]
    return chains + [("-w temporal=motion=flow", ["-w", "temporal=motion=flow"])]


def filter_costs(args, sets, work: Path, log) -> dict:
    """Whole-process time of each preset (and optical-flow temporal smoothing) against the same
    job without filters, in interleaved rounds whose order rotates."""
    i, o = peers.split_job(args.filters_job)
    chains = filter_chains()
    walls: dict = {label: [] for label, _ in chains}
    for r in range(args.repeats):
        k = r % len(chains)
        for label, extra in chains[k:] + chains[:k]:
            outdir = work / "filters"
            shutil.rmtree(outdir, ignore_errors=True)
            outdir.mkdir(parents=True)
            cmd = peers.build("bary-comp", sets[i], o, outdir, peers.Settings(jobs=args.jobs))
            res = run(cmd.argv + extra, timeout_s=args.timeout)
            shutil.rmtree(outdir, ignore_errors=True)
            if not res.ok:
                log(f"  [{r + 1}/{args.repeats}] {label:<26} FAILED rc={res.rc}: {res.stderr_tail.strip()[-200:]}")
                continue
            walls[label].append(res.wall_s)
            log(f"  [{r + 1}/{args.repeats}] {label:<26} {res.wall_s:7.2f} s")
    base = median(walls["baseline"]) if walls["baseline"] else None
    out = {"job": args.filters_job, "chains": {}}
    log(f"\nW filters ({args.filters_job}, {args.width}x{args.height}, median of {args.repeats}):")
    for label, runs in walls.items():
        m = median(runs) if runs else None
        added = m / base - 1 if m and base else None
        out["chains"][label] = {"runs": runs, "median_s": m, "added": added}
        log(f"  {label:<26} {fmt(m, '7.2f')} s" + ("" if added is None or label == "baseline" else f"  {added:+.0%}"))
    return out


# --------------------------------------------------------------------------------------------
# startup, memory flatness


def startup(log, n=5) -> dict:
    cases = {
        "bary-comp --help": peers.bary_comp_argv0() + ["--help"],
        "python -c pass": [sys.executable, "-c", "pass"],
        "python -c 'import numpy, OpenImageIO'": [sys.executable, "-c", "import numpy, OpenImageIO"],
    }
    out = {}
    for name, argv in cases.items():
        runs = [run(argv) for _ in range(n + 1)][1:]  # the first one warms the page cache
        ok = all(r.ok for r in runs)
        out[name] = {
            "cmd": shlex.join(argv),
            "ok": ok,
            "median_s": median([r.wall_s for r in runs]),
            "maxrss_mb": median([r.maxrss_mb for r in runs]),
        }
        if not ok:
            out[name]["stderr_tail"] = runs[-1].stderr_tail[-600:]
        state = "" if ok else f"  FAILED: {(runs[-1].stderr_tail.strip().splitlines() or [''])[-1][:100]}"
        log(f"  startup {name:<42} {out[name]['median_s'] * 1000:7.0f} ms (median of {n}){state}")
    return out


def memory_check(args, sets, work: Path, log) -> dict:
    """Peak RSS of bary-comp (and the floor) on a short vs a long sequence of hard-linked frames."""
    i, o = peers.split_job(args.memory_job)
    long = data.link_long_sequence(sets[i], args.memory_frames)
    first = data.FIRST_FRAME
    lengths = [args.memory_short, args.memory_frames]
    res: dict = {"job": args.memory_job, "frames": lengths, "tools": {}}
    for tool in args.memory_tools.split(","):
        res["tools"][tool] = {}
        for n in lengths:
            outdir = work / f"mem-{tool}-{n}"
            shutil.rmtree(outdir, ignore_errors=True)
            outdir.mkdir(parents=True)
            if tool == "bary-comp":
                cmd = peers.build(tool, long, o, outdir, peers.Settings(jobs=args.jobs))
                cmd.argv += ["--frames", f"{first}-{first + n - 1}"]
            else:  # the floor and peers take whole directories: link a sequence of n frames
                cmd = peers.build(tool, data.link_long_sequence(sets[i], n), o, outdir, peers.Settings())
            if cmd is None:
                continue
            r = run(cmd.argv, tree_rss=args.tree_rss, timeout_s=args.timeout)
            shutil.rmtree(outdir, ignore_errors=True)
            res["tools"][tool][n] = r.as_dict()
            log(
                f"  memory {tool:<10} {n:5d} frames: maxRSS {r.maxrss_mb:7.0f} MB"
                + (f", tree {r.tree_rss_mb:7.0f} MB" if r.tree_rss_mb else "")
                + f", {r.wall_s:7.1f} s"
                + ("" if r.ok else f"  FAILED rc={r.rc}: {r.stderr_tail.strip()[-200:]}")
            )
        a, b = (res["tools"][tool].get(n) for n in lengths)
        if a and b and a["rc"] == 0 and b["rc"] == 0:
            ratio = b["maxrss_mb"] / a["maxrss_mb"]
            res["tools"][tool]["ratio"] = ratio
            log(f"  memory {tool:<10} peak RSS {lengths[1]} / {lengths[0]} frames = {ratio:.2f}")
    return res


# --------------------------------------------------------------------------------------------


def parse(argv):
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="jobs: " + ", ".join(peers.JOBS),
    )
    ap.add_argument("--frames", type=int, default=48)
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--only", default=",".join(peers.JOBS), help="comma-separated jobs (default: all)")
    ap.add_argument("--tools", default=",".join(peers.TOOLS), help="comma-separated (default: %(default)s)")
    ap.add_argument("--quick", action="store_true", help="smoke run: 640x360, 8 frames, 1 repeat")
    ap.add_argument("--json", type=Path, help="write machine-readable results here")
    ap.add_argument("--data", type=Path, default=data.DEFAULT_ROOT, help="cache of test sequences and outputs")
    ap.add_argument(
        "--png-level",
        type=int,
        default=peers.BARY_PNG_LEVEL,
        help="zlib level of PNG output, every tool (default: bary-comp's, %(default)s)",
    )
    ap.add_argument(
        "--png-filter",
        type=int,
        default=peers.BARY_PNG_FILTER,
        help="libpng filter flags for floor/ffmpeg/oiiotool (default: bary-comp's SUB, %(default)s)",
    )
    ap.add_argument("--png-alt-level", type=int, help="add a column per tool with this zlib level (:zN), *-png jobs")
    ap.add_argument("--jobs", type=int, help="bary-comp --jobs N (default: the tool's)")
    ap.add_argument("--bary-jobs", default="", help="extra bary-comp columns with --jobs N, e.g. 1,2")
    ap.add_argument(
        "--same-picture",
        action="store_true",
        help=f"add a {SAME_PICTURE} column for PNG inputs: bary-comp making ffmpeg's picture "
        "(--blend-space display --w-colorspace Raw)",
    )
    ap.add_argument("--bary-args", default="", help="extra arguments for bary-comp, e.g. '--blend-space display'")
    ap.add_argument("--floor-threads", type=int, default=2)
    ap.add_argument("--tree-rss", action="store_true", help="also sample the summed RSS of the process tree (psutil)")
    ap.add_argument(
        "--wait-quiet",
        type=float,
        default=0,
        metavar="S",
        help="before each run wait up to S seconds for the machine to be idle (shared machines)",
    )
    ap.add_argument("--timeout", type=float, default=1800, help="kill a run after this many seconds")
    ap.add_argument("--no-verify", action="store_true", help="skip checking the peers against numpy first")
    ap.add_argument("--no-startup", action="store_true")
    ap.add_argument("--no-jobs", action="store_true", help="skip the sequence jobs (e.g. with --memory)")
    ap.add_argument("--kernels", action="store_true", help="also run the kernel / filter micro-benchmarks")
    ap.add_argument("--memory", action="store_true", help="memory flatness: 50 vs 1000 frames")
    ap.add_argument("--memory-frames", type=int, default=1000)
    ap.add_argument("--memory-short", type=int, default=50)
    ap.add_argument("--memory-job", default="exr-exr")
    ap.add_argument("--memory-tools", default="bary-comp,floor")
    ap.add_argument(
        "--filters",
        action="store_true",
        help="W filter cost: each preset and -w temporal=motion=flow against no filters, whole process",
    )
    ap.add_argument("--filters-job", default="exr-exr")
    ap.add_argument(
        "--video-input",
        action="store_true",
        help="a video input job: ProRes T1 + PNG T0 and W -> mp4, bary-comp against ffmpeg",
    )
    ap.add_argument("--scheduler", help="Dask hook: add a bary-comp column run with --scheduler ADDR")
    a = ap.parse_args(argv)
    if a.quick:
        a.width, a.height, a.frames, a.repeats = 640, 360, 8, 1
        a.memory_frames, a.memory_short = min(a.memory_frames, 100), min(a.memory_short, 10)
    for j in a.only.split(",") + [a.memory_job, a.filters_job]:
        peers.split_job(j)
    return a


def main(argv=None) -> int:
    args = parse(argv)
    log = lambda *x: print(*x, flush=True)  # noqa: E731
    peers.ensure_installed(log=log)
    vers = peers.versions()
    log("versions: " + "; ".join(f"{k} {v}" for k, v in vers.items()))
    log("bary-comp: " + shlex.join(peers.bary_comp_argv0()))
    report: dict = {
        "meta": {
            "args": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
            "versions": vers,
            "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "processor": platform.processor()},
            "time": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
    }
    jobs = args.only.split(",")
    extra_inputs = ({peers.split_job(args.memory_job)[0]} if args.memory else set()) | (
        {peers.split_job(args.filters_job)[0]} if args.filters else set()
    )
    needed = sorted({peers.split_job(j)[0] for j in jobs} | extra_inputs)
    sets = data.ensure(
        needed, width=args.width, height=args.height, frames=args.frames, seed=args.seed, root=args.data, log=log
    )
    work = Path(tempfile.mkdtemp(prefix="run-", dir=args.data))
    rc = 0
    try:
        if not args.no_verify:
            from benchmarks.verify import verify

            log("checking the peers against numpy (320x180, 2 frames) ...")
            peer_tools = [t for t in args.tools.split(",") if t in ("ffmpeg", "oiiotool")]
            report["verify"] = verify(jobs, peer_tools, root=args.data, log=log) if peer_tools else {}
        if not args.no_startup:
            report["startup"] = startup(log)
        if not args.no_jobs:
            vs = variants(args)
            report["jobs"] = run_jobs(args, sets, vs, work, log)
            print_tables(report["jobs"], sets, args, log)
            if any(not s.get("ok") and s.get("runs") for d in report["jobs"].values() for s in d.values()):
                rc = 1
        if args.memory:
            log(f"\nmemory flatness ({args.memory_job}, {args.width}x{args.height}):")
            report["memory"] = memory_check(args, sets, work, log)
        if args.filters:
            log(f"\nW filter cost ({args.filters_job}):")
            report["filters"] = filter_costs(args, sets, work, log)
        if args.video_input:
            from benchmarks.video_input import run_video_input

            log("\nvideo input (ProRes T1 + PNG T0 and W -> mp4):")
            report["video_input"] = run_video_input(args, work, log)
        if args.kernels:
            from benchmarks import kernels

            log("\nkernels:")
            kw, kh = (1920, 1080) if args.quick else (args.width, args.height)  # cache effects: keep 1080p
            report["kernels"] = kernels.run_all(width=kw, height=kh, log=log)
    finally:
        shutil.rmtree(work, ignore_errors=True)
        if args.json:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.write_text(json.dumps(report, indent=1, default=str) + "\n")
            log(f"\nresults written to {args.json}")
    return rc


if __name__ == "__main__":
    sys.exit(main())
