"""Feedback latency of ``bary-comp tune``: input event to new picture painted, in headless Chromium.

For each case the tuner runs as a user starts it (``bary-comp tune ... --no-browser
--preview-width 960``, its own process), Debian's Chromium opens the page through Selenium, and a
slider of the chain is moved one step at a time with the keyboard (a real ``input`` event), 50
times. The page itself measures each change (``window.tunerLatency``): ``performance.now()`` in
the input handler, and again in the ``requestAnimationFrame`` after the new images' ``load``.
``first`` is the first new picture (a proxy where the preview is narrower than the frame;
``proxies`` counts them), ``exact`` the exact view that replaces it once the slider rests (80 ms
after the proxy is painted). Each change is waited for before the next (nothing queues), and
every value is new (no cached view is reused: each layout gets a tuner of its own). ``fetch``
is the time to the first picture's bytes received (the rest of ``first`` is the browser
decoding and painting them).
``cpu/chg`` is the tuner process's CPU time per change (user + system), which the machine's
load does not inflate; ``benchmarks/tuner_steps.py`` splits it into the steps of the request.

    python -m benchmarks.tuner_latency                      # sample and 1920x1080 EXR, both layouts
    python -m benchmarks.tuner_latency --cases exr --changes 20 --json tuner.json
    python -m benchmarks.tuner_latency --changes 0 --playback-s 20     # playback fps only
    git archive --prefix=base/ HEAD~3 | tar -x -C /tmp     # before and after, in turns
    python -m benchmarks.tuner_latency --cases exr --trees base=/tmp/base,new=. --rounds 3

The 1080p EXR frames come from benchmarks/data.py (8 frames, cached in benchmarks/.data/).
Chromium and its driver are installed with apt-get when missing and running as root. The load
average and the share of the other cores' time (other work on a shared machine) are printed
with each case: latency on a busy machine is not latency on an idle one.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
#: Ceiling of each wait: a hung page fails the benchmark instead of hanging it.
SAFETY_NET_S = 300

#: name -> (chain the tuner starts with, filter index whose slider moves, parameter)
CHAINS = {
    "pointwise": ("hue=shift_deg=30,saturation=factor=1.4", 0, "shift_deg"),
    "blur": ("hue=shift_deg=30,blur=sigma_px=3", 1, "sigma_px"),
}
#: The composite alone; W | W after the chain | composite; A | B side by side (B a copy of A,
#: A's slider moves).
LAYOUTS = ("single", "side", "ab")


def _have_browser() -> bool:
    return os.path.exists(CHROMIUM) and os.path.exists(CHROMEDRIVER)


def ensure_browser(log=print) -> None:
    if _have_browser():
        return
    if os.geteuid() != 0 or not shutil.which("apt-get"):
        sys.exit("missing Chromium: sudo apt-get install -y chromium chromium-driver")
    log("installing chromium and chromium-driver with apt-get ...")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(["apt-get", "update", "-qq"], env=env, check=False)
    subprocess.run(
        ["apt-get", "install", "-y", "-qq", "--no-install-recommends", "chromium", "chromium-driver"],
        env=env,
        check=False,
    )
    if not _have_browser():
        sys.exit("apt-get did not install chromium and chromium-driver")


def inputs(case: str, log=print) -> tuple[list[str], str]:
    """The three input folders of a case and a description."""
    if case == "sample":
        root = REPO / "sample_sequences"
        return [str(root / k) for k in ("T0", "T1", "W")], "sample_sequences (480x270 PNG)"
    from benchmarks import data

    sets = data.ensure(("exr",), width=1920, height=1080, frames=8, log=log)
    s = sets["exr"]
    return [str(s.dir(k)) for k in data.SEQUENCES], "1920x1080 EXR half ZIP (benchmarks/data.py)"


class TunerProcess:
    """``bary-comp tune`` in its own process, as a user runs it."""

    def __init__(self, folders: list[str], chain: str, preview_width: int, workdir: str, tree: Path = REPO):
        cmd = [
            sys.executable,
            "-m",
            "bary_comp",
            "tune",
            *folders,
            "--no-browser",
            "-w",
            chain,
            "--preview-width",
            str(preview_width),
            "--save",
            os.path.join(workdir, "look.toml"),
        ]
        # ``tree``: the checkout whose code runs (another one is put ahead of the installed one).
        env = dict(os.environ, PYTHONPATH=str(tree))
        self.proc = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=workdir, env=env
        )
        self.url = self.proc.stdout.readline().strip()
        if not self.url.startswith("http://"):
            self.close()
            raise SystemExit(f"the tuner of {tree} did not start")

    def cpu_s(self) -> float:
        """CPU seconds the tuner process has used (user + system, all its threads)."""
        with open(f"/proc/{self.proc.pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def open_browser(profile: str):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
        f"--user-data-dir={profile}",
        "--window-size=1600,1000",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=options)
    driver.set_script_timeout(SAFETY_NET_S)
    return driver


def wait_for(driver, script: str) -> None:
    end = time.monotonic() + SAFETY_NET_S
    while time.monotonic() < end:
        if driver.execute_script(f"return ({script});"):
            return
        time.sleep(0.01)
    error = driver.execute_script("return document.getElementById('error').textContent;")
    raise SystemExit(f"the page did not answer ({script}); page error: {error!r}")


def percentile(values: list[float], q: float) -> float:
    """Nearest-rank percentile (p95 of 50 changes: the 48th smallest)."""
    ordered = sorted(values)
    rank = max(1, min(len(ordered), -(-len(ordered) * q // 100)))
    return ordered[int(rank) - 1]


def load_state() -> tuple[float, float | None]:
    from benchmarks.measure import machine_busy_s

    return os.getloadavg()[0], machine_busy_s()


def measure(driver, tuner: TunerProcess, layout: str, index: int, param: str, changes: int) -> dict:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select

    driver.get(tuner.url)
    wait_for(driver, "document.body.dataset.ready === '1' && Number(document.body.dataset.rendered) > 0")
    if layout == "single":
        count = driver.execute_script("return Number(document.body.dataset.rendered);")
        Select(driver.find_element(By.ID, "layout")).select_by_value("single")
        wait_for(driver, f"Number(document.body.dataset.rendered) > {count}")
    elif layout == "ab":
        count = driver.execute_script("return Number(document.body.dataset.rendered);")
        driver.find_element(By.ID, "b-from-a").click()
        Select(driver.find_element(By.ID, "compare")).select_by_value("side")
        wait_for(driver, f"Number(document.body.dataset.rendered) > {count} && document.body.dataset.busy === '0'")
    slider = driver.find_element(
        By.CSS_SELECTOR, f'.filter[data-index="{index}"] input[type=range][data-param="{param}"]'
    )
    proxies = driver.execute_script("return window.tunerLatency.proxies;")
    cpu = tuner.cpu_s()
    for _ in range(changes):
        done = driver.execute_script("return window.tunerLatency.exact.length;")
        slider.send_keys(Keys.ARROW_RIGHT)
        wait_for(driver, f"window.tunerLatency.exact.length > {done} && document.body.dataset.busy === '0'")
    cpu = tuner.cpu_s() - cpu
    got = driver.execute_script("return window.tunerLatency;")
    return {
        "first": got["first"][-changes:],
        "exact": got["exact"][-changes:],
        # A page from before ``fetched`` was recorded has none.
        "fetched": got.get("fetched", [])[-changes:],
        "proxies": got["proxies"] - proxies,
        "cpu_s": cpu,
    }


def playback(driver, tuner: TunerProcess, seconds: float) -> dict:
    """Play from the first frame for ``seconds``: frames shown, dropped and the page's fps."""
    from selenium.webdriver.common.by import By

    driver.get(tuner.url)
    wait_for(driver, "document.body.dataset.ready === '1' && Number(document.body.dataset.rendered) > 0")
    driver.find_element(By.ID, "play").click()
    wait_for(driver, "Number(document.body.dataset.shown) > 0")  # the clock starts at the first frame
    time.sleep(seconds)
    got = driver.execute_script("""const d = document.body.dataset;
        return {shown: Number(d.shown), dropped: Number(d.dropped), fps: Number(d.fps), sequence_fps: state.fps};""")
    driver.find_element(By.ID, "play").click()
    return got


def parse_trees(text: str) -> list[tuple[str, Path]]:
    """``label=PATH,...`` (a bare PATH is labelled by its folder name); empty: this checkout."""
    trees = []
    for item in filter(None, text.split(",")):
        label, _, path = item.rpartition("=")
        folder = Path(path).resolve()
        if not (folder / "bary_comp" / "__main__.py").exists():
            sys.exit(f"--trees: {folder} is not a checkout of bary-comp")
        trees.append((label or folder.name, folder))
    return trees or [("current", REPO)]


def latency_row(case, described, name, param, layout, tree, round_, args, got, loads, busy) -> dict:
    row = {
        "case": case,
        "inputs": described,
        "chain_name": name,
        "chain": CHAINS[name][0],
        "moved": param,
        "layout": layout,
        "tree": tree,
        "round": round_,
        "changes": args.changes,
        "preview_width": args.preview_width,
        "proxies_first": got["proxies"],
        **{f"{k}_p{q}_ms": round(percentile(got[k], q), 1) for k in ("first", "exact") for q in (50, 95)},
        "fetched_p50_ms": round(percentile(got["fetched"], 50), 1) if got["fetched"] else None,
        # Load-independent: what the tuner's process computes per change.
        "server_cpu_ms_per_change": round(got["cpu_s"] * 1000 / args.changes, 1),
        "load_average": [round(v, 2) for v in loads],
        "machine_busy_share": None if busy is None else round(busy, 2),
        "first_ms": [round(v, 1) for v in got["first"]],
        "exact_ms": [round(v, 1) for v in got["exact"]],
        "fetched_ms": [round(v, 1) for v in got["fetched"]],
    }
    fetched = "-" if row["fetched_p50_ms"] is None else row["fetched_p50_ms"]
    print(
        f"{case:<6} {name:<10} {layout:<7} {tree:<8} {got['proxies']:>7} "
        f"{row['first_p50_ms']:>10} {row['first_p95_ms']:>10} {fetched:>10} "
        f"{row['exact_p50_ms']:>10} {row['exact_p95_ms']:>10} {row['server_cpu_ms_per_change']:>8}"
        f"  load {loads[0]:.1f}->{loads[1]:.1f}, cores busy {'?' if busy is None else f'{busy:.0%}'}",
        flush=True,
    )
    return row


def summary(rows: list[dict]) -> list[dict]:
    """Medians over the rounds of each case, chain, layout and tree."""
    import statistics

    groups: dict = {}
    for r in rows:
        if "layout" in r:
            groups.setdefault((r["case"], r["chain_name"], r["layout"], r["tree"]), []).append(r)
    out = []
    for (case, chain, layout, tree), rs in groups.items():
        med = {
            k: round(statistics.median(r[k] for r in rs), 1)
            for k in ("first_p50_ms", "first_p95_ms", "exact_p95_ms", "server_cpu_ms_per_change")
        }
        out.append({"case": case, "chain": chain, "layout": layout, "tree": tree, "rounds": len(rs), **med})
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.tuner_latency", description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default="sample,exr", help="comma-separated: sample, exr")
    ap.add_argument("--chains", default=",".join(CHAINS), help=f"comma-separated: {', '.join(CHAINS)}")
    ap.add_argument("--layouts", default=",".join(LAYOUTS), help="comma-separated: single, side, ab")
    ap.add_argument("--changes", type=int, default=50)
    ap.add_argument("--preview-width", type=int, default=960)
    ap.add_argument(
        "--trees",
        default="",
        help="label=PATH,...: checkouts to compare (e.g. a `git archive` of an earlier commit), "
        "run one after the other within each round (default: this checkout)",
    )
    ap.add_argument("--rounds", type=int, default=1, help="repeat everything this many times (medians at the end)")
    ap.add_argument(
        "--playback-s",
        type=float,
        default=10.0,
        help="then play each case for this long with the pointwise chain (0: do not)",
    )
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args(argv)
    trees = parse_trees(args.trees)
    # Stopped with SIGTERM, the browser and the tuner are still closed (the finally blocks run).
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(1))
    ensure_browser()
    results = []
    print(
        f"{'case':<6} {'chain':<10} {'layout':<7} {'tree':<8} {'proxies':>7} {'first p50':>10} {'first p95':>10} "
        f"{'fetch p50':>10} {'exact p50':>10} {'exact p95':>10} {'cpu/chg':>8}  machine"
    )
    with tempfile.TemporaryDirectory(prefix="bary-tuner-bench-") as work:
        driver = open_browser(os.path.join(work, "profile"))
        try:
            for round_ in range(args.rounds):
                for case in args.cases.split(",") if args.changes > 0 else ():
                    folders, described = inputs(case)
                    for name in args.chains.split(","):
                        chain, index, param = CHAINS[name]
                        for layout in args.layouts.split(","):
                            # Trees in turns, the first one alternating between rounds.
                            for label, tree in trees[:: -1 if round_ % 2 else 1]:
                                # A tuner of its own per layout: the page starts again from the
                                # chain's first values, whose views another layout's run has cached.
                                tuner = TunerProcess(folders, chain, args.preview_width, work, tree)
                                try:
                                    load0, busy0 = load_state()
                                    t0 = time.monotonic()
                                    got = measure(driver, tuner, layout, index, param, args.changes)
                                    wall = time.monotonic() - t0
                                    load1, busy1 = load_state()
                                finally:
                                    tuner.close()
                                cores = os.cpu_count() or 1
                                busy = None if busy0 is None else (busy1 - busy0) / (wall * cores)
                                results.append(
                                    latency_row(
                                        case,
                                        described,
                                        name,
                                        param,
                                        layout,
                                        label,
                                        round_,
                                        args,
                                        got,
                                        (load0, load1),
                                        busy,
                                    )
                                )
            for case in args.cases.split(",") if args.playback_s > 0 else ():
                folders, _ = inputs(case)
                for label, tree in trees:
                    tuner = TunerProcess(folders, CHAINS["pointwise"][0], args.preview_width, work, tree)
                    try:
                        load0, _ = load_state()
                        got = playback(driver, tuner, args.playback_s)
                        load1, _ = load_state()
                    finally:
                        tuner.close()
                    due = got["shown"] + got["dropped"]
                    mean = got["shown"] / due * got["sequence_fps"] if due else 0.0
                    results.append(
                        {
                            "case": case,
                            "tree": label,
                            "playback_s": args.playback_s,
                            **got,
                            "mean_fps": round(mean, 2),
                            "load_average": [round(load0, 2), round(load1, 2)],
                        }
                    )
                    print(
                        f"{case:<6} {label:<8} playback {args.playback_s:g} s at {got['sequence_fps']:g} fps: "
                        f"{got['shown']} frames shown, {got['dropped']} dropped ({mean:.1f} fps; "
                        f"{got['fps']:.1f} in the last second)  load {load0:.1f}->{load1:.1f}",
                        flush=True,
                    )
        finally:
            driver.quit()
    medians = summary(results)
    if args.rounds > 1 or len(trees) > 1:
        print(f"\nmedians over {args.rounds} round(s): first p50, first p95, exact p95, cpu/chg (ms)")
        for m in medians:
            print(
                f"{m['case']:<6} {m['chain']:<10} {m['layout']:<7} {m['tree']:<8} {m['first_p50_ms']:>8} "
                f"{m['first_p95_ms']:>8} {m['exact_p95_ms']:>8} {m['server_cpu_ms_per_change']:>8}"
            )
    if args.json:
        Path(args.json).write_text(
            json.dumps(
                {
                    "time_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                    "cores": os.cpu_count(),
                    "trees": {label: str(tree) for label, tree in trees},
                    "results": results,
                    "medians": medians,
                },
                indent=2,
            )
            + "\n"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
