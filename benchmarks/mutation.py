"""Mutation testing: does the suite fail when the core modules compute wrong values?

    python -m benchmarks.mutation                     # every mutant, 1 job (276: 20-40 min on 2 cores)
    python -m benchmarks.mutation --module blend,dtype
    python -m benchmarks.mutation --only blend.1a2b3c4d --show   # replay one, print its diff
    python -m benchmarks.mutation --list              # the mutants, without running anything
    python -m benchmarks.mutation --jobs 2 --full-suite
    python -m benchmarks.mutation --survivors-of benchmarks/.data/mutation.json   # after new tests
    python -m benchmarks.mutation --without 'tests/**/test_kills_*.py'    # score without them

Each mutant (``benchmarks/mutants.py``) is applied to a private copy of the repository in a
temporary folder, never to the working tree, and the tests that exercise its module run there
(``pytest -x -q -p no:cacheprovider``, PYTHONPATH pointing at the copy, no bytecode written so a
mutant is never replaced by a stale .pyc). A mutant is killed when the tests fail or run past the
timeout, and survives when they pass. Before the mutants, the unmutated copy must pass and a
known-bad mutant must be killed (proof that the tests import the copy).

Results go to ``benchmarks/.data/mutation.json`` and, for runs without ``--only``, to a new
section of ``docs/testing.md`` with the score per module and every surviving mutant, marked
with the reason from ``benchmarks/mutation_equivalent.toml`` when it is explained as equivalent.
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
import threading
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict
from pathlib import Path

if __package__ in (None, ""):  # `python benchmarks/mutation.py`
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks.mutants import ROOT, TARGETS, Mutant, all_mutants, target  # noqa: E402

DATA = ROOT / "benchmarks" / ".data"
DOC = ROOT / "docs" / "testing.md"
EQUIVALENT = ROOT / "benchmarks" / "mutation_equivalent.toml"
_COPY_IGNORE = shutil.ignore_patterns(
    ".git", ".venv", ".v", "__pycache__", ".pytest_cache", ".hypothesis", "*.egg-info", ".data", "docs"
)
# A mutant that must be killed: the blend computing T0 - T1 instead of T1 - T0.
_CANARY = ("bary_comp/pipeline/blend.py", "diff = np.subtract(t1, t0)", "diff = np.subtract(t0, t1)")


def _pytest_command(tests: list[str], basetemp: Path) -> list[str]:
    # A fixed Hypothesis seed: a mutant is killed or not on every run alike. A private basetemp:
    # pytest runs elsewhere on the machine never clean up this run's temporary files.
    return [
        sys.executable,
        "-m",
        "pytest",
        "-x",
        "-q",
        "-p",
        "no:cacheprovider",
        "--hypothesis-seed=0",
        f"--basetemp={basetemp}",
        *tests,
    ]


class Copy:
    """A private copy of the repository in which one mutant at a time is applied."""

    def __init__(self, parent: Path, index: int, without: str | None = None):
        self.root = parent / f"tree{index}"
        shutil.copytree(ROOT, self.root, ignore=_COPY_IGNORE, symlinks=True)
        for path in self.root.glob(without) if without else ():
            path.unlink()
        self.env = dict(os.environ, PYTHONPATH=str(self.root), PYTHONDONTWRITEBYTECODE="1")
        self.env.pop("OCIO", None)

    def imports_itself(self) -> bool:
        out = subprocess.run(
            [sys.executable, "-c", "import bary_comp; print(bary_comp.__file__)"],
            cwd=self.root,
            env=self.env,
            capture_output=True,
            text=True,
        )
        return out.stdout.strip().startswith(str(self.root))

    def run(self, tests: list[str], timeout_s: float, path: str | None = None, text: str | None = None) -> dict:
        """Run ``tests`` with ``path`` replaced by ``text`` (restored afterwards)."""
        original = None
        if path is not None:
            file = self.root / path
            original = file.read_text(encoding="utf-8")
            file.write_text(text, encoding="utf-8")
        shutil.rmtree(self.root / ".hypothesis", ignore_errors=True)
        start = time.monotonic()
        proc = subprocess.Popen(
            _pytest_command(tests, self.root.parent / f"{self.root.name}-tmp"),
            cwd=self.root,
            env=self.env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,
        )
        try:
            output, _ = proc.communicate(timeout=timeout_s)
            status = "survived" if proc.returncode == 0 else ("no tests" if proc.returncode == 5 else "killed")
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            output, _ = proc.communicate()
            status = "timeout"
        finally:
            if original is not None:
                (self.root / path).write_text(original, encoding="utf-8")
        lines = [line for line in (output or "").splitlines() if line.strip()]
        failed = next((line for line in lines if line.startswith(("FAILED", "ERROR"))), lines[-1] if lines else "")
        return {
            "status": status,
            "seconds": round(time.monotonic() - start, 2),
            "returncode": proc.returncode,
            "first_failure": failed[:300],
            "tail": "\n".join(lines[-15:]) if status != "survived" else "",
        }


def _tests_for(module: str, full: bool, copy: Copy) -> list[str]:
    if full:
        return ["tests"]
    return [t for t in target(module).tests if (copy.root / t.split("::")[0]).exists()]


def _check_copy(copy: Copy, modules: list[str], full: bool) -> dict[str, float]:
    """Baseline seconds per module's tests; raises SystemExit when the copy is not sound."""
    if not copy.imports_itself():
        raise SystemExit("mutation: the copy does not import its own bary_comp package")
    baseline = {}
    for module in modules:
        result = copy.run(_tests_for(module, full, copy), timeout_s=1800)
        if result["status"] != "survived":
            raise SystemExit(f"mutation: the unmutated tests of {module} fail:\n{result['tail']}")
        baseline[module] = result["seconds"]
        print(f"baseline {module}: {result['seconds']:.1f} s", flush=True)
    path, before, after = _CANARY
    source = (ROOT / path).read_text(encoding="utf-8")
    if before not in source:
        raise SystemExit(f"mutation: {path} no longer holds {before!r}; update _CANARY")
    canary = copy.run(_tests_for("blend", full, copy), timeout_s=1800, path=path, text=source.replace(before, after))
    if canary["status"] != "killed":
        raise SystemExit("mutation: a known-bad blend survived: the tests do not run the mutated copy")
    return baseline


_PARTIAL_LOCK = threading.Lock()


def _write_partial(path: str, results: dict) -> None:
    """The results so far, so that a run stopped half-way still says what it found."""
    with _PARTIAL_LOCK:
        DATA.mkdir(parents=True, exist_ok=True)
        text = json.dumps(dict(results), indent=1)
        Path(path).with_suffix(".partial.json").write_text(text, encoding="utf-8")


def _equivalents() -> dict[str, str]:
    if not EQUIVALENT.exists():
        return {}
    with open(EQUIVALENT, "rb") as f:
        return {k: v["reason"] for k, v in tomllib.load(f).items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.mutation", description=__doc__.splitlines()[0])
    parser.add_argument("--module", help="comma-separated modules: " + ",".join(t.key for t in TARGETS))
    parser.add_argument("--only", help="comma-separated mutant ids to run (no docs section is written)")
    parser.add_argument(
        "--survivors-of",
        metavar="JSON",
        help="run again only the survivors of an earlier run (its other mutants keep their "
        "results: tests are only ever added) and report the merged score",
    )
    parser.add_argument("--list", action="store_true", help="print the mutants and stop")
    parser.add_argument("--show", action="store_true", help="print each mutant's diff as it runs")
    parser.add_argument("--jobs", type=int, default=1, choices=(1, 2), help="mutants in parallel (default 1)")
    parser.add_argument(
        "--timeout-factor",
        type=float,
        default=4.0,
        help="timeout per mutant: this times the unmutated run of its tests, at least 60 s",
    )
    parser.add_argument("--full-suite", action="store_true", help="run the whole suite for every mutant")
    parser.add_argument(
        "--without",
        metavar="GLOB",
        help="test files left out of the copy, e.g. 'tests/**/test_kills_*.py' for the score before those tests",
    )
    parser.add_argument("--json", default=str(DATA / "mutation.json"), help="machine-readable results")
    parser.add_argument("--no-docs", action="store_true", help="do not add a section to docs/testing.md")
    args = parser.parse_args(argv)

    modules = args.module.split(",") if args.module else None
    mutants = all_mutants(set(modules) if modules else None)
    if args.only:
        wanted = set(args.only.split(","))
        mutants = [m for m in mutants if m.id in wanted]
        unknown = wanted - {m.id for m in mutants}
        if unknown:
            raise SystemExit(f"mutation: no mutant {', '.join(sorted(unknown))} (see --list)")
    earlier: dict[str, dict] = {}
    if args.survivors_of:
        earlier = json.loads(Path(args.survivors_of).read_text(encoding="utf-8"))["results"]
        mutants = [m for m in mutants if m.id in earlier]
        gone = set(earlier) - {m.id for m in mutants}
        if gone:
            raise SystemExit(
                f"mutation: {len(gone)} mutants of that run no longer exist (the code changed); run them all again"
            )
    if args.list:
        for m in mutants:
            print(f"{m.id}  {m.path}:{m.line}  {m.function}  {m.operator}: {m.original!r} -> {m.replacement!r}")
        print(f"{len(mutants)} mutants")
        return 0
    kept = {k: v for k, v in earlier.items() if v["status"] in ("killed", "timeout")}
    to_run = [m for m in mutants if m.id not in kept]
    used = list(dict.fromkeys(m.module for m in to_run))
    command = "python -m benchmarks.mutation " + " ".join(argv if argv is not None else sys.argv[1:])
    started = time.time()
    with tempfile.TemporaryDirectory(prefix="bary-mutation-") as tmp:
        copies = [Copy(Path(tmp), i, args.without) for i in range(args.jobs)]
        baseline = _check_copy(copies[0], used, args.full_suite)
        sources = {t.path: (ROOT / t.path).read_text(encoding="utf-8") for t in TARGETS}
        free = list(copies)
        results: dict[str, dict] = dict(kept)

        def one(m: Mutant) -> None:
            copy = free.pop()
            try:
                timeout = max(60.0, args.timeout_factor * baseline[m.module])
                results[m.id] = copy.run(
                    _tests_for(m.module, args.full_suite, copy), timeout, m.path, m.apply(sources[m.path])
                )
            finally:
                free.append(copy)
            r = results[m.id]
            _write_partial(args.json, results)
            print(
                f"{len(results):4d}/{len(mutants)} {m.id:18s} {r['status']:9s} {r['seconds']:6.1f} s  "
                f"{m.path}:{m.line} {m.operator}",
                flush=True,
            )
            if args.show:
                print(m.diff())
                print("  " + r["first_failure"])

        with ThreadPoolExecutor(args.jobs) as pool:
            list(pool.map(one, to_run))
    wall_s = time.time() - started
    report = _report(mutants, results, baseline, command, wall_s, args)
    DATA.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(report, indent=1), encoding="utf-8")
    print(
        f"score {report['killed']}/{report['total']} killed ({report['score']:.1%}), "
        f"{len(report['survivors'])} survived, wall {wall_s / 60:.1f} min; JSON: {args.json}"
    )
    if not args.only and not args.no_docs:
        from benchmarks.mutation_report import add_section

        add_section(DOC, report)
        print(f"section added to {DOC.relative_to(ROOT)}")
    return 0


def _report(mutants, results, baseline, command, wall_s, args) -> dict:
    equivalent = _equivalents()
    per_module = {}
    for m in mutants:
        row = per_module.setdefault(m.module, {"total": 0, "killed": 0, "equivalent": 0})
        row["total"] += 1
        status = results[m.id]["status"]
        if status in ("killed", "timeout"):
            row["killed"] += 1
        elif m.id in equivalent:
            row["equivalent"] += 1
    killed = sum(r["killed"] for r in per_module.values())
    survivors = [
        dict(asdict(m), diff=m.diff(), result=results[m.id], equivalent=equivalent.get(m.id))
        for m in mutants
        if results[m.id]["status"] not in ("killed", "timeout")
    ]
    return {
        "command": command,
        "date_utc": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "wall_s": round(wall_s, 1),
        "jobs": args.jobs,
        "full_suite": args.full_suite,
        "total": len(mutants),
        "killed": killed,
        "score": killed / len(mutants) if mutants else 1.0,
        "per_module": per_module,
        "baseline_s": baseline,
        "survivors": survivors,
        "results": {m.id: dict(results[m.id], path=m.path, line=m.line, operator=m.operator) for m in mutants},
    }


if __name__ == "__main__":
    sys.exit(main())
