"""The README's option table, written by hand, against the render command's parameters
(``RENDER``): every option is in the table, the table names no option the command lacks, and a
closed choice written ``--flag a\\|b`` lists the command's choices in their order."""

import re
import typing
from enum import Enum
from pathlib import Path

from bary_comp.cli.app import RENDER

README = Path(__file__).resolve().parents[2] / "README.md"


def table_rows() -> list[str]:
    """The first column of each row of the README's ``### Options`` table."""
    lines = README.read_text(encoding="utf-8").split("### Options\n", 1)[1].splitlines()
    table = lines[: next(i for i, line in enumerate(lines) if line.startswith("###"))]
    return [line.split(" | ")[0] for line in table if line.startswith("| `")]


def flags(param) -> list[str]:
    """The command-line words of ``param`` (both of an on/off pair; Typer's ``--x/--no-x`` for a
    flag declared without words)."""
    decls = param.decls or ("--" + param.name.replace("_", "-"),)
    words = [w.strip() for d in decls for w in d.split("/")]
    if param.type is bool and not param.decls:
        words.append("--no-" + param.name.replace("_", "-"))
    return words


def enum_of(type_) -> type[Enum] | None:
    for t in (type_, *typing.get_args(type_)):
        if isinstance(t, type) and issubclass(t, Enum):
            return t
    return None


OPTIONS = [p for p in RENDER if not p.argument]
NAMED = {flag for row in table_rows() for flag in re.findall(r"(?<![\w-])--?[a-z][a-z0-9-]*", row)}


def test_the_table_names_every_option():
    assert [p.name for p in OPTIONS if not set(flags(p)) & NAMED] == []


def test_the_table_names_no_option_the_command_lacks():
    assert NAMED - {f for p in OPTIONS for f in flags(p)} == set()


def test_the_table_gives_closed_choices_as_the_command_does():
    by_flag = {f: p for p in OPTIONS for f in flags(p)}
    written = [m for row in table_rows() for m in re.findall(r"(--[a-z0-9-]+) ([a-z0-9]+(?:\\\|[a-z0-9]+)+)", row)]
    assert len(written) >= 4
    for flag, words in written:
        choices = enum_of(by_flag[flag].type)
        assert choices is not None, flag
        assert words.split("\\|") == [c.value for c in choices], flag
