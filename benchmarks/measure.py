"""Run one command and measure it: wall time, CPU time and peak RSS, from ``os.wait4``.

``os.wait4`` returns the rusage of the child *including the descendants it waited for*: user and sys
time are summed over the whole process tree, and ``ru_maxrss`` is the peak RSS of the largest single
process in it (Linux reports the max over the tree, not a sum). When workers run side by side (a
process pool), their concurrent sum can be sampled as well with ``tree_rss=True`` (psutil, polled
every ``poll_s``; sampling misses short peaks and costs a little CPU).

Peak RSS needs a small launcher: a child started straight from this (large) Python process inherits
its memory high-water mark at exec (subprocess uses vfork, and Linux folds the old mm's peak into
the child's ``ru_maxrss``), so ``/bin/true`` would "peak" at the harness's size. The command is
therefore run under ``/usr/bin/time -f %M`` (GNU time, about 1 MB), which forks it from itself and
reports its clean peak; without GNU time a ``python -S`` launcher does the same (about 9 MB floor).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path


@dataclass
class Run:
    argv: list[str]
    rc: int
    wall_s: float
    user_s: float
    sys_s: float
    maxrss_mb: float  # largest single process of the tree
    tree_rss_mb: float | None = None  # sampled peak of the tree's summed RSS, when asked
    stderr_tail: str = ""
    output_bytes: int | None = None
    other_cpu_s: float | None = None  # CPU time the rest of the machine used during the run
    extra: dict = field(default_factory=dict)

    @property
    def cpu_s(self) -> float:
        return self.user_s + self.sys_s

    @property
    def ok(self) -> bool:
        return self.rc == 0

    @property
    def other_cores(self) -> float:
        """Average cores used by other processes while this one ran."""
        return (self.other_cpu_s or 0.0) / self.wall_s if self.wall_s > 0 else 0.0

    @property
    def busy(self) -> bool:
        """Did something else use a noticeable share of the machine meanwhile (> 0.25 cores)?"""
        return self.other_cores > 0.25

    def as_dict(self) -> dict:
        d = asdict(self)
        d["cpu_s"] = self.cpu_s
        d["other_cores"] = self.other_cores
        return d


GNU_TIME = "/usr/bin/time" if os.access("/usr/bin/time", os.X_OK) else shutil.which("time")

# fallback launcher: fork + exec the command, wait for it, write its ru_maxrss (KiB) to argv[1]
_PY_LAUNCHER = """
import os, sys
pid = os.fork()
if pid == 0:
    try:
        os.execvp(sys.argv[2], sys.argv[2:])
    except OSError as e:
        sys.stderr.write('cannot start %s: %s\\n' % (sys.argv[2], e))
        os._exit(127)
_, status, ru = os.wait4(pid, 0)
with open(sys.argv[1], 'w') as f:
    f.write('%d\\n' % ru.ru_maxrss)
code = os.waitstatus_to_exitcode(status)
sys.exit(code if code >= 0 else 128 - code)
"""


def launcher(argv: list[str], rss_file: str) -> list[str]:
    if GNU_TIME:
        return [GNU_TIME, "-f", "%M", "-o", rss_file, *argv]
    return [sys.executable, "-S", "-c", _PY_LAUNCHER, rss_file, *argv]


def _read_rss_kib(path: str) -> float | None:
    try:
        lines = [x for x in Path(path).read_text().split() if x.strip()]
        return float(lines[-1]) if lines else None  # GNU time may print a signal note first
    except (OSError, ValueError):
        return None


def machine_busy_s() -> float | None:
    """CPU seconds the whole machine has been busy since boot (from /proc/stat), or None."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return None
    busy = sum(v[:8]) - v[3] - (v[4] if len(v) > 4 else 0)  # all but idle and iowait
    return busy / os.sysconf("SC_CLK_TCK")


def _tree_rss_sampler(pid: int, poll_s: float, result: list, stop: threading.Event) -> None:
    try:
        import psutil
    except ImportError:
        return
    peak = 0
    try:
        root = psutil.Process(pid)
    except psutil.Error:
        return
    while not stop.is_set():
        total = 0
        try:
            procs = [root] + root.children(recursive=True)
        except psutil.Error:
            break
        for p in procs:
            with contextlib.suppress(psutil.Error):
                total += p.memory_info().rss
        peak = max(peak, total)
        stop.wait(poll_s)
    result.append(peak)


def run(
    argv: list[str],
    *,
    env: dict | None = None,
    cwd: str | os.PathLike | None = None,
    tree_rss: bool = False,
    poll_s: float = 0.05,
    timeout_s: float | None = None,
    tail_chars: int = 2000,
) -> Run:
    """Run ``argv`` to completion; stdout is discarded, stderr kept (its tail is reported)."""
    with tempfile.TemporaryFile() as err, tempfile.NamedTemporaryFile("r", suffix=".rss") as rss:
        busy0 = machine_busy_s()
        t0 = time.perf_counter()
        try:
            p = subprocess.Popen(
                launcher(list(argv), rss.name), stdout=subprocess.DEVNULL, stderr=err, env=env, cwd=cwd
            )
        except OSError as e:
            return Run(list(argv), 127, 0.0, 0.0, 0.0, 0.0, stderr_tail=f"cannot start: {e}")
        sampled: list = []
        stop = threading.Event()
        sampler = None
        if tree_rss:
            sampler = threading.Thread(target=_tree_rss_sampler, args=(p.pid, poll_s, sampled, stop), daemon=True)
            sampler.start()
        timer = None
        if timeout_s:
            timer = threading.Timer(timeout_s, p.kill)
            timer.start()
        _, status, ru = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t0
        busy1 = machine_busy_s()
        if timer:
            timer.cancel()
        p.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
        stop.set()
        if sampler:
            sampler.join()
        err.seek(0)
        tail = err.read().decode("utf-8", "replace")[-tail_chars:]
        child_kib = _read_rss_kib(rss.name)
    return Run(
        argv=list(argv),
        rc=p.returncode,
        wall_s=wall,
        user_s=ru.ru_utime,
        sys_s=ru.ru_stime,
        maxrss_mb=(child_kib if child_kib is not None else ru.ru_maxrss) / 1024.0,  # Linux: KiB
        tree_rss_mb=(sampled[0] / 2**20) if sampled else None,
        stderr_tail=tail,
        # the harness's own sampler thread counts as "other"; it is small
        other_cpu_s=max(0.0, busy1 - busy0 - ru.ru_utime - ru.ru_stime)
        if busy0 is not None and busy1 is not None
        else None,
    )


def dir_bytes(path: str | os.PathLike) -> int:
    """Total size of the regular files under path (or of the file itself)."""
    p = Path(path)
    if p.is_file():
        return p.stat().st_size
    return sum(f.stat().st_size for f in p.rglob("*") if f.is_file())


def warm(paths) -> int:
    """Read files once so that the timed runs see a warm page cache; returns bytes read."""
    n = 0
    buf = bytearray(1 << 20)
    for path in paths:
        with open(path, "rb", buffering=0) as f:
            while True:
                k = f.readinto(buf)
                if not k:
                    break
                n += k
    return n


def median(xs):
    xs = sorted(xs)
    if not xs:
        return float("nan")
    m = len(xs) // 2
    return xs[m] if len(xs) % 2 else 0.5 * (xs[m - 1] + xs[m])
