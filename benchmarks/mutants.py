"""The mutation list: small wrong changes to the core modules, generated from their source.

Each mutant changes one expression or statement of one function named in ``TARGETS``. The list
is a pure function of the source files: the same files give the same mutants, in the same order,
with the same ids (``<module>.<8 hex digits>``, a hash of the file, the function, the operator,
the original text, the replacement and its occurrence), so an id stays valid while the code it
names is unchanged, and ``--only ID`` replays it.

Operators (what a slip of the keyboard or of the mind does to numeric code):
- ``arith``: ``+`` <-> ``-``, ``*`` <-> ``/``, ``**`` -> ``*``;
- ``compare``: ``<`` <-> ``<=``, ``>`` <-> ``>=``, ``==`` <-> ``!=``, ``in`` <-> ``not in``,
  ``is`` <-> ``is not``;
- ``const``: an int in a subscript (a channel, a bound) ``n`` -> ``n + 1``, a float ``x`` ->
  ``x * 0.99`` (2.4 -> 2.376), 0.0 -> 0.001;
- ``bool``: ``and`` <-> ``or``, ``not x`` -> ``x``, ``True`` <-> ``False``;
- ``swap``: the first two positional arguments of a numpy or OpenCV call exchanged;
- ``unclamp``: ``np.clip``/``fmax``/``fmin``/``maximum``/``minimum``/``nan_to_num``/``max``/``min``
  replaced by its first argument (``max``/``min`` when given two or more);
- ``slice``: a slice bound that is a name moved by one (``[:channels]`` -> ``[:channels + 1]``);
- ``drop``: a statement that works by side effect (a call, an augmented assignment, an
  assignment to a subscript) replaced by ``pass``.

Argument checks (the test of an ``if`` that only raises) and error messages are not mutated, and
each source line gives one mutant (``_PRIORITY`` says which).
"""

from __future__ import annotations

import ast
import hashlib
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# One mutant per source line: the first in file order of the first operator in this order.
_PRIORITY = ("unclamp", "slice", "arith", "swap", "const", "compare", "drop", "bool")


@dataclass(frozen=True)
class Target:
    """A module to mutate: its file, the functions (qualified names) whose code is mutated, and
    the test files (or pytest node ids) that exercise them."""

    key: str
    path: str
    functions: tuple[str, ...]
    tests: tuple[str, ...]


def _test(name: str) -> str:
    """``tests/.../NAME[::node]``: the test folders mirror the packages, so the file is
    looked up by its name (a file not written yet is left out when the tests run)."""
    file, sep, node = name.partition("::")
    found = sorted((ROOT / "tests").rglob(file))
    path = found[0].relative_to(ROOT).as_posix() if found else f"tests/{file}"
    return path + sep + node


# Renders through the whole pipeline, checked against numpy: they exercise every module below.
_RENDERS = (_test("test_pipeline.py"), _test("test_cli.py"))


def _tests(key: str, *own: str) -> tuple[str, ...]:
    return tuple(map(_test, own)) + _RENDERS + (_test(f"test_kills_{key}.py"),)


TARGETS = (
    Target(
        "blend",
        "bary_comp/pipeline/blend.py",
        ("composite", "_strips", "_blend_rows", "blend_weights"),
        _tests("blend", "test_blend.py"),
    ),
    Target(
        "dtype",
        "bary_comp/io/dtype.py",
        ("to_float32", "to_half", "_half_cast", "to_uint", "codes_to_float32"),
        _tests("dtype", "test_dtype.py", "test_images.py", "test_png_read.py"),
    ),
    Target(
        "loader",
        "bary_comp/pipeline/load.py",
        (
            "DecodedFrame.colour",
            "DecodedFrame.alpha",
            "_sanitise",
            "InputLoader.__init__",
            "InputLoader.load",
            "InputLoader._decode",
            "InputLoader.selection",
            "InputLoader.to_frame",
            "InputLoader._decode_tables",
            "Bands.rows",
        ),
        _tests("loader", "test_images.py", "test_faults.py::test_nan_and_inf_policy", "test_kills_plan.py"),
    ),
    Target(
        "transfer",
        "bary_comp/colour/transfer.py",
        ("_decode", "_encode", "decode_lut", "linear_to_srgb_uint8", "_srgb_codes"),
        _tests("transfer", "test_colour.py"),
    ),
    Target(
        "convert",
        "bary_comp/colour/convert.py",
        ("_through_imagebuf", "Conversion.__call__", "Conversion.decode_lut", "conversion"),
        _tests("convert", "test_colour.py", "test_inspect.py", "test_kills_loader.py"),
    ),
    Target(
        "spaces",
        "bary_comp/colour/spaces.py",
        ("detect_input_space", "linear_counterpart", "srgb_counterpart", "choose_working_space"),
        _tests("spaces", "test_colour.py", "test_inspect.py", "test_kills_convert.py"),
    ),
    Target(
        "read",
        "bary_comp/io/read.py",
        ("pixel_format", "_select", "read_pixels", "RowReader.__init__", "RowReader.rows", "_place_in_display_window"),
        _tests("read", "test_images.py", "test_png_read.py"),
    ),
    Target(
        "png_read",
        "bary_comp/io/png_read.py",
        ("decode", "_unfilter", "_stored_stream"),
        _tests("png_read", "test_png_read.py", "test_images.py"),
    ),
    Target(
        "channels",
        "bary_comp/io/channels.py",
        ("Selection.indices", "_pick", "select_channels"),
        _tests("channels", "test_images.py", "test_inspect.py"),
    ),
    Target(
        "sequence",
        "bary_comp/io/sequence.py",
        ("parse_frames", "FramePattern.path", "FramePattern.matches_digits", "FramePattern.scan", "_group_directory"),
        _tests("sequence", "test_sequence.py", "test_inspect.py"),
    ),
    Target(
        "plan",
        "bary_comp/pipeline/plan.py",
        ("_timeline", "_map_frames"),
        _tests("plan", "test_sequence.py", "test_inspect.py"),
    ),
    Target(
        "input_plan",
        "bary_comp/pipeline/input_plan.py",
        ("InputPlan.source_frame",),
        _tests("plan", "test_sequence.py", "test_inspect.py"),
    ),
    Target(
        "write",
        "bary_comp/io/write.py",
        ("ImageWriter._open_oiio", "_set_attribute"),
        _tests("write", "test_images.py"),
    ),
    Target(
        "png",
        "bary_comp/io/png.py",
        ("sub_filtered", "_header", "_text_chunk", "PngStream.write_rows"),
        _tests("png", "test_png.py", "test_images.py"),
    ),
    Target(
        "video",
        "bary_comp/io/video_write.py",
        ("_pad_even", "encoded_size", "to_planes", "planes_from_codes"),
        _tests("video", "test_video.py"),
    ),
)


@dataclass(frozen=True)
class Mutant:
    id: str
    module: str  # Target.key
    path: str  # relative to the repository root
    function: str
    operator: str
    line: int
    original: str  # the source text replaced
    replacement: str
    start: int  # character offsets of the replaced text in the file
    end: int

    def apply(self, source: str) -> str:
        return source[: self.start] + self.replacement + source[self.end :]

    def diff(self) -> str:
        return (
            f"-{self.original}\n+{self.replacement}"
            if "\n" not in self.original
            else ("\n".join("-" + line for line in self.original.splitlines()) + "\n+" + self.replacement)
        )


_ARITH = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult, ast.Pow: ast.Mult}
_COMPARE = {
    ast.Lt: ast.LtE,
    ast.LtE: ast.Lt,
    ast.Gt: ast.GtE,
    ast.GtE: ast.Gt,
    ast.Eq: ast.NotEq,
    ast.NotEq: ast.Eq,
    ast.In: ast.NotIn,
    ast.NotIn: ast.In,
    ast.Is: ast.IsNot,
    ast.IsNot: ast.Is,
}
_CLAMPS = {"clip", "fmax", "fmin", "maximum", "minimum", "nan_to_num", "max", "min"}
_NOT_NUMERIC = (ast.JoinedStr, ast.Tuple, ast.List, ast.Dict, ast.Set)
# Swapping the arguments of these changes nothing (or only fails loudly): not worth a run.
_COMMUTATIVE = {
    "add",
    "multiply",
    "fmax",
    "fmin",
    "maximum",
    "minimum",
    "max",
    "min",
    "isinstance",
    "getattr",
    "setattr",
    "hasattr",
    "replace",
    "get",
    "setdefault",
    "attribute",
    "join",
    "pack",
    "unpack_from",
}


def _callee(call: ast.Call) -> str:
    f = call.func
    return f.attr if isinstance(f, ast.Attribute) else (f.id if isinstance(f, ast.Name) else "")


def _array_library(call: ast.Call) -> bool:
    """A numpy or OpenCV call: swapping its arguments gives wrong values, where swapping the
    arguments of the project's own functions mostly gives a TypeError."""
    f = call.func
    return isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id in ("np", "cv2")


def _is_text(node: ast.AST) -> bool:
    return isinstance(node, _NOT_NUMERIC) or (isinstance(node, ast.Constant) and isinstance(node.value, (str, bytes)))


def _expression_mutants(node: ast.AST, index: bool):
    """(operator, replacement node or source text) for one expression node; ``index`` says that
    it is (part of) a subscript, where an integer is a channel, an axis or a bound."""
    if isinstance(node, ast.BinOp) and type(node.op) in _ARITH and not (_is_text(node.left) or _is_text(node.right)):
        yield "arith", ast.BinOp(node.left, _ARITH[type(node.op)](), node.right)
    elif isinstance(node, ast.Compare):
        for i, op in enumerate(node.ops):
            if type(op) in _COMPARE:
                ops = list(node.ops)
                ops[i] = _COMPARE[type(op)]()
                yield "compare", ast.Compare(node.left, ops, node.comparators)
    elif isinstance(node, ast.Constant) and type(node.value) in (int, float, bool):
        value = node.value
        if isinstance(value, bool):
            yield "bool", ast.Constant(not value)
        elif isinstance(value, int):
            if index:
                yield "const", ast.Constant(value + 1)
        else:
            yield "const", ast.Constant(float(f"{value * 0.99:.6g}") if value else 0.001)
    elif isinstance(node, ast.BoolOp):
        yield "bool", ast.BoolOp(ast.Or() if isinstance(node.op, ast.And) else ast.And(), node.values)
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
        yield "bool", node.operand
    elif isinstance(node, ast.Call) and not any(isinstance(a, ast.Starred) for a in node.args):
        first, second = node.args[:2] if len(node.args) >= 2 else (None, None)
        if (
            first is not None
            and _array_library(node)
            and ast.dump(first) != ast.dump(second)
            and _callee(node) not in _COMMUTATIVE
            and not any(isinstance(a, (ast.Constant, *_NOT_NUMERIC)) for a in (first, second))
        ):
            args = [node.args[1], node.args[0], *node.args[2:]]
            yield "swap", ast.Call(node.func, args, node.keywords)
        if _callee(node) in _CLAMPS and (len(node.args) >= 2 or _array_library(node)):
            yield "unclamp", node.args[0]
    elif isinstance(node, ast.Slice):
        for side in ("lower", "upper"):
            bound = getattr(node, side)
            if isinstance(bound, (ast.Name, ast.Attribute)):
                moved = ast.Slice(node.lower, node.upper, node.step)
                setattr(moved, side, ast.BinOp(bound, ast.Add(), ast.Constant(1)))
                yield "slice", moved


def _statement_mutant(node: ast.stmt):
    side_effect = (
        (isinstance(node, ast.Expr) and isinstance(node.value, ast.Call))
        or isinstance(node, ast.AugAssign)
        or (isinstance(node, ast.Assign) and all(isinstance(t, ast.Subscript) for t in node.targets))
    )
    if side_effect:
        yield "drop", "pass"


def _functions(tree: ast.Module):
    """(qualified name, node) of every function, methods as ``Class.method``."""
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node.name, node
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    yield f"{node.name}.{item.name}", item


def _skipped(node: ast.AST, parents: dict) -> bool:
    """Code that only checks arguments or words an error: raise statements, the test of an ``if``
    whose body only raises, docstrings and f-string parts."""
    while node in parents:
        parent = parents[node]
        if isinstance(parent, (ast.Raise, ast.JoinedStr, ast.FormattedValue)):
            return True
        if isinstance(parent, ast.If) and node is parent.test and all(isinstance(s, ast.Raise) for s in parent.body):
            return True
        if isinstance(parent, ast.Expr) and isinstance(node, ast.Constant) and isinstance(node.value, str):
            return True
        node = parent
    return False


def _offsets(source: str) -> list[int]:
    starts, total = [0], 0
    for line in source.splitlines(keepends=True):
        total += len(line.encode("utf-8"))
        starts.append(total)
    return starts


def mutants_of(target: Target, root: Path = ROOT) -> list[Mutant]:
    source = (root / target.path).read_text(encoding="utf-8")
    encoded = source.encode("utf-8")
    tree = ast.parse(source)
    line_starts = _offsets(source)
    functions = dict(_functions(tree))
    missing = [f for f in target.functions if f not in functions]
    if missing:
        raise ValueError(f"{target.path}: no function {', '.join(missing)}")

    def span(node) -> tuple[int, int]:
        start = line_starts[node.lineno - 1] + node.col_offset
        end = line_starts[node.end_lineno - 1] + node.end_col_offset
        # Offsets are in bytes of UTF-8; convert back to characters.
        return len(encoded[:start].decode("utf-8")), len(encoded[:end].decode("utf-8"))

    found: list[Mutant] = []
    seen: dict[tuple, int] = {}
    for name in target.functions:
        func = functions[name]
        parents = {child: parent for parent in ast.walk(func) for child in ast.iter_child_nodes(parent)}
        body = func.body[1:] if ast.get_docstring(func) is not None else func.body
        nodes = [n for stmt in body for n in ast.walk(stmt)]
        for node in nodes:
            if not hasattr(node, "lineno") or _skipped(node, parents):
                continue
            if isinstance(node, ast.stmt):
                pairs = list(_statement_mutant(node))
            elif isinstance(node, ast.expr) and not _annotation(node, parents):
                pairs = list(_expression_mutants(node, _in_subscript(node, parents)))
            else:
                pairs = []
            for operator, new in pairs:
                start, end = span(node)
                original = source[start:end]
                text = new if isinstance(new, str) else ast.unparse(ast.fix_missing_locations(new))
                if isinstance(node, ast.expr) and not isinstance(node, ast.Slice) and not isinstance(new, str):
                    text = f"({text})"
                mutated = source[:start] + text + source[end:]
                try:
                    ast.parse(mutated)
                except SyntaxError:
                    continue
                key = (target.path, name, operator, original, text)
                seen[key] = seen.get(key, 0) + 1
                digest = hashlib.sha1(repr(key + (seen[key],)).encode()).hexdigest()[:8]
                found.append(
                    Mutant(
                        f"{target.key}.{digest}",
                        target.key,
                        target.path,
                        name,
                        operator,
                        node.lineno,
                        original,
                        text,
                        start,
                        end,
                    )
                )
    found.sort(key=lambda m: (m.start, m.end, m.operator, m.replacement))
    # A long formula gives a dozen mutants on one line; the first of the kind most likely to
    # give wrong values without an exception says as much, and keeps the run short.
    best: dict[int, Mutant] = {}
    for m in found:
        rank = _PRIORITY.index(m.operator)
        if m.line not in best or rank < _PRIORITY.index(best[m.line].operator):
            best[m.line] = m
    return sorted(best.values(), key=lambda m: (m.start, m.end))


def _in_subscript(node: ast.AST, parents: dict) -> bool:
    while node in parents:
        parent = parents[node]
        if isinstance(parent, ast.Subscript) and node is parent.slice:
            return True
        if not isinstance(parent, (ast.Tuple, ast.Slice, ast.UnaryOp, ast.BinOp)):
            return False
        node = parent
    return False


def _annotation(node: ast.AST, parents: dict) -> bool:
    while node in parents:
        parent = parents[node]
        if isinstance(parent, ast.arg) or (isinstance(parent, ast.AnnAssign) and node is parent.annotation):
            return True
        node = parent
    return False


def all_mutants(modules: set[str] | None = None, root: Path = ROOT) -> list[Mutant]:
    out: list[Mutant] = []
    for target in TARGETS:
        if modules is None or target.key in modules:
            out.extend(mutants_of(target, root))
    return out


def target(key: str) -> Target:
    for t in TARGETS:
        if t.key == key:
            return t
    raise KeyError(key)
