"""The import graph of bary_comp/: no cycles, dependencies stated at the top of each
module, and a command line whose ``--help`` loads none of the heavy libraries.

The graph is read from the source with ast (every ``import``, at any depth), not from
``sys.modules``, so a cycle hidden inside a function still counts.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("bary_comp",)
# The command line and the package's lazy API import the rest on first use: `bary-comp --help` must
# not pay for numpy, OpenImageIO, OpenCV and PyAV (about a second on a busy machine).
LAZY = ("bary_comp/__init__.py", "bary_comp/cli/")
HEAVY = ("numpy", "OpenImageIO", "cv2", "av")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in sorted((REPO / pkg).rglob("*.py"))}


def _imports(name: str, path: Path, modules: dict[str, Path]):
    """(imported project module, ast node) for every import statement in the file."""
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[: len(package) - node.level + 1] + ([node.module] if node.module else []))
            targets = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in modules] or [base]
        elif isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in modules:  # "bary_comp.io.read.x" -> the module it names
                target = target.rpartition(".")[0]
            if target and target != name:
                yield target, node


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    return {name: {t for t, _ in _imports(name, path, modules)} for name, path in modules.items()}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), iteratively."""
    index, low, on_stack, stack, found, counter = {}, {}, set(), [], [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter[0]
                    counter[0] += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles():
    assert _cycles(_graph()) == []


def test_project_imports_are_at_the_top_of_modules():
    """Inside a function only where start-up time asks for it (the command line, the lazy API) or
    where the import is the point (a worker's warm-up, marked noqa: F401)."""
    modules = _modules()
    inner = []
    for name, path in modules.items():
        if str(path.relative_to(REPO)).startswith(LAZY):
            continue
        lines = path.read_text(encoding="utf-8").splitlines()
        for target, node in _imports(name, path, modules):
            if node.col_offset and "noqa: F401" not in lines[node.lineno - 1]:
                inner.append(f"{path.relative_to(REPO)}:{node.lineno} imports {target}")
    assert inner == []


@pytest.mark.parametrize("argv", [["--help"], ["inspect", "--help"], ["--version"]])
def test_help_loads_no_heavy_library(argv):
    code = (
        "import sys\nfrom bary_comp.cli.app import main\n"
        f"try:\n    main({argv!r})\nexcept SystemExit as exc:\n    assert exc.code in (0, None), exc.code\n"
        f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, check=True)
    assert result.stdout.strip().splitlines()[-1] == "[]", result.stdout


# docs/architecture.md's layer order, lowest first: a module imports modules of its own layer or of
# a lower one, never of a higher one. colour and io share a layer (colour detection reads headers, a
# video header names its colour space); the module graph above keeps them free of cycles.
LAYERS = (
    ("errors", "settings", "version", "objects", "rowwise"),
    ("colour", "io"),
    ("filters",),
    ("pipeline",),
    ("recipe",),
    ("lookdev",),
    ("proxy",),
    ("scene",),
    ("cli",),
    ("", "__main__"),  # the public API in bary_comp/__init__.py, and python -m bary_comp
)
# The imports against the order, by design: the plan writes the render's recipe into an image
# output's metadata and the runner into a video's tags (docs/architecture.md); no other pipeline
# module imports the recipe package.
UPWARD = {
    ("bary_comp.pipeline.plan", "bary_comp.recipe.record"),
    ("bary_comp.pipeline.runner", "bary_comp.recipe.record"),
}


def _layer(module: str) -> int:
    part = module.split(".")[1] if "." in module else ""
    for number, names in enumerate(LAYERS):
        if part in names:
            return number
    raise AssertionError(f"{module}: its package {part!r} is in no layer of LAYERS (docs/architecture.md)")


def _upward_imports(graph: dict[str, set[str]]) -> list[str]:
    return sorted(
        f"{a} imports {b}"
        for a, targets in graph.items()
        for b in targets
        if _layer(b) > _layer(a) and (a, b) not in UPWARD
    )


def test_the_layer_check_finds_an_upward_import():
    assert _upward_imports({"bary_comp.io.read": {"bary_comp.pipeline.load"}}) == [
        "bary_comp.io.read imports bary_comp.pipeline.load"
    ]
    assert _upward_imports({"bary_comp.pipeline.load": {"bary_comp.io.read"}}) == []


def test_imports_follow_the_layer_order():
    assert _upward_imports(_graph()) == []


def test_the_layers_are_the_documented_ones():
    text = (REPO / "docs" / "architecture.md").read_text(encoding="utf-8")
    assert (
        "`cli` -> `scene` -> `proxy` -> `lookdev` -> `recipe` -> `pipeline` -> `filters` -> `colour`, `io` -> `settings`, `errors`"
        in text
    )
