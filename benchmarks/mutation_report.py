"""The section a mutation run adds to docs/testing.md: score per module, surviving mutants."""

from __future__ import annotations

from pathlib import Path

_MARK = "<!-- mutation runs: newest last -->"

_HEAD = f"""# Testing

## Mutation testing

`python -m benchmarks.mutation` makes small wrong changes (mutants) to the core modules and runs
the tests that exercise each module against every one of them: a mutant the tests do not fail on
(a *survivor*) is a wrong value the suite cannot see. It is a benchmark-like tool, not part of CI.

```sh
python -m benchmarks.mutation                       # every mutant, one job
python -m benchmarks.mutation --module blend,loader # some modules (names: --help)
python -m benchmarks.mutation --list                # the mutant list, with ids
python -m benchmarks.mutation --only ID --show      # replay one mutant (no section written here)
python -m benchmarks.mutation --jobs 2 --full-suite # the whole suite for each mutant
python -m benchmarks.mutation --without 'tests/**/test_kills_*.py'  # score without those tests
python -m benchmarks.mutation --survivors-of benchmarks/.data/mutation.json # only the last survivors again
```

- The mutants come from `benchmarks/mutants.py`: operators `arith` (+ - * / **), `compare`
  (< <= > >= == != in is), `const` (ints + 1, floats x 0.99, as 2.4 -> 2.376), `bool`
  (and/or, not, True/False), `swap` (the first two arguments of a numpy/OpenCV call), `unclamp`
  (clip, fmax, fmin, max, min, nan_to_num replaced by their first argument), `slice` (a bound
  moved by one), `drop` (a statement with a side effect replaced by `pass`), in the functions
  `TARGETS` names, which also maps each module to the test files that exercise it. The list is
  the same on every run; an id is a hash of the mutant and stays valid while its code is unchanged.
- Each mutant is applied to a private copy of the repository in a temporary folder (the working
  tree is never changed) and runs `pytest -x -q -p no:cacheprovider --hypothesis-seed=0` there,
  with `PYTHONPATH` at the copy and no bytecode written. A run past 4x the unmutated time (at
  least 60 s) counts as killed. Before the mutants, the unmutated copy must pass and a blend
  computing `T0 - T1` must be killed, which proves that the tests import the copy.
- A survivor is either killed by a new test (`tests/test_kills_<module>.py`, each
  comparing with an independent numpy computation) or explained as equivalent in
  `benchmarks/mutation_equivalent.toml` (why it cannot change any output); the reason is shown
  beside it below.
- Each run without `--only` adds a section below; the full results are in
  `benchmarks/.data/mutation.json` (git-ignored).

{_MARK}
"""


def _section(report: dict) -> str:
    lines = [
        f"### Run of {report['date_utc']}",
        "",
        f"`{report['command'].strip()}`: {report['total']} mutants, {report['jobs']} job(s), "
        f"{'whole suite' if report['full_suite'] else 'mapped test files'}, wall "
        f"{report['wall_s'] / 60:.1f} min. Score **{report['killed']}/{report['total']} killed "
        f"({report['score']:.1%})**; survivors explained as equivalent: "
        f"{sum(1 for s in report['survivors'] if s['equivalent'])}, not explained: "
        f"{sum(1 for s in report['survivors'] if not s['equivalent'])}.",
        "",
        "| module | mutants | killed | score | equivalent survivors |",
        "| --- | ---: | ---: | ---: | ---: |",
    ]
    for module, row in report["per_module"].items():
        lines.append(
            f"| {module} | {row['total']} | {row['killed']} | {row['killed'] / row['total']:.0%} | "
            f"{row['equivalent']} |"
        )
    if report["survivors"]:
        lines += ["", "Surviving mutants:", ""]
    for s in report["survivors"]:
        status = "" if s["result"]["status"] == "survived" else f" ({s['result']['status']})"
        why = f"equivalent: {s['equivalent']}" if s["equivalent"] else "**not explained**"
        lines += [
            f"- `{s['id']}` {s['path']}:{s['line']} `{s['function']}` {s['operator']}{status}; {why}",
            "",
            "  ```diff",
            *("  " + line for line in s["diff"].splitlines()),
            "  ```",
        ]
    return "\n".join(lines) + "\n"


def add_section(doc: Path, report: dict) -> None:
    text = doc.read_text(encoding="utf-8") if doc.exists() else _HEAD
    if _MARK not in text:
        text = text.rstrip("\n") + "\n\n" + _HEAD[_HEAD.index("## Mutation testing") :]
    doc.write_text(text.rstrip("\n") + "\n\n" + _section(report), encoding="utf-8")
