"""Reading a recipe: TOML data (``tomllib``), checked key by key, never evaluated.

Every problem is collected and reported at once, each naming the recipe file, the line and
the key (``shot.toml: line 7: inputs.light#2.weight: missing``). Relative paths are relative
to the recipe's folder; nothing is expanded (no ``~``, no environment variables).
"""

from __future__ import annotations

import datetime
import os
import tomllib
from enum import StrEnum
from pathlib import Path
from typing import Any

from bary_comp.errors import BaryCompError, UsageError
from bary_comp.filters import Chain, FilterError, parse
from bary_comp.filters.chainfile import filters_of_table
from bary_comp.io.sequence import parse_frames
from bary_comp.pipeline.inputs import Inputs, Light, Ramp, even_knots, light_inputs, ramp_inputs, three_inputs
from bary_comp.pipeline.light_groups import light_group_lights
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe.lines import Key, key_lines, key_text, line_of
from bary_comp.recipe.model import (
    FORMAT_VERSION,
    INPUT_FIELDS,
    LIGHT_KEYS,
    OUTPUT_PATH_KEY,
    SETTINGS,
    Recipe,
    kind_name,
    with_paths,
)
from bary_comp.settings import RampBasis

_TOP_KEYS = ("version", "inputs", "render", "output")
# The keys of [inputs] in each form; the form is told by "paintings" (a ramp) or "light" (lights).
_THREE_KEYS = ("T0", "T1", "W", *INPUT_FIELDS)
_LIGHTS_KEYS = ("T0", "t0_layer", "t0_colorspace", "light", "light_group")
_GROUP_KEYS = ("weight", "layers", "paintings", "chains")
_RAMP_KEYS = ("paintings", "knots", "basis", "W", "w_layer", "w_colorspace", "chain")
MISSING = object()  # a key that is absent or whose value was refused (the problem is recorded)


def _what(value: object) -> str:
    """A TOML value's type in words."""
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, (datetime.date, datetime.time)):
        return "a date or time"
    return type(value).__name__


class Reader:
    """Checks the values of one recipe, collecting a line per problem."""

    def __init__(self, text: str, folder: str):
        self.lines = key_lines(text)
        self.folder = folder
        self.found: list[tuple[int, str]] = []  # (line, problem)

    def problem(self, key: Key, what: str) -> None:
        line = line_of(self.lines, key)
        self.found.append((line or 0, f"{'' if line is None else f'line {line}: '}{key_text(key)}: {what}"))

    @property
    def problems(self) -> list[str]:
        """The problems in the order of their lines."""
        return [text for _, text in sorted(self.found, key=lambda item: item[0])]

    def keys(self, table: dict, key: Key, valid: tuple[str, ...], where: str) -> None:
        for name in table:
            if name not in valid:
                self.problem(key + (name,), f"unknown key; {where} keys: {', '.join(valid)}")

    def table(self, data: dict, key: Key, *, required: bool = False) -> dict:
        value = data.get(key[-1], MISSING)
        if value is MISSING:
            if required:
                self.problem(key, f"missing: a recipe needs a [{key_text(key)}] table")
            return {}
        if not isinstance(value, dict):
            self.problem(key, f"must be a table ([{key_text(key)}]), got {_what(value)}")
            return {}
        return value

    def value(self, table: dict, key: Key, kind: type | str, *, required: bool = False, low=None, high=None) -> Any:
        """The checked value of ``key`` in ``table`` (``MISSING`` when absent or refused)."""
        value = table.get(key[-1], MISSING)
        if value is MISSING:
            if required:
                self.problem(key, f"missing: must be {kind_name(kind)}")
            return MISSING
        got = self._convert(value, kind)
        if got is MISSING:
            self.problem(key, f"must be {kind_name(kind)}, got {_what(value)} {_shown(value)}")
            return MISSING
        number = isinstance(got, (int, float)) and not isinstance(got, bool)
        if number and ((low is not None and got < low) or (high is not None and got > high)):
            span = f"at least {low}" if high is None else f"{low} to {high}"
            self.problem(key, f"must be {span}, got {got!r}")
            return MISSING
        if kind == "frames" and isinstance(got, str):
            try:
                parse_frames(got)
            except BaryCompError as exc:
                self.problem(key, exc.message.removeprefix("--frames: "))
                return MISSING
        return got

    def _convert(self, value: object, kind: type | str) -> Any:
        if isinstance(kind, type) and issubclass(kind, StrEnum):
            return kind(value) if isinstance(value, str) and value in set(kind) else MISSING
        if kind == "bool":
            return value if isinstance(value, bool) else MISSING
        if isinstance(value, bool):
            return MISSING
        if kind == "int":
            return value if isinstance(value, int) else MISSING
        if kind == "float":
            return float(value) if isinstance(value, (int, float)) else MISSING
        if kind == "str":
            return value if isinstance(value, str) else MISSING
        if kind == "path":
            return self.path(value) if isinstance(value, str) and value else MISSING
        if kind == "frames":
            if isinstance(value, str):
                return value
            if isinstance(value, list) and value and all(isinstance(f, int) and not isinstance(f, bool) for f in value):
                return tuple(value)
            return MISSING
        raise AssertionError(f"unknown kind {kind!r}")

    def path(self, value: str) -> str:
        return os.path.abspath(os.path.join(self.folder, value))

    def chain(self, table: dict, key: Key) -> Chain | None:
        """A W chain: a filtergraph string, or an array of tables as in a chain file."""
        value = table.get(key[-1], MISSING)
        if value is MISSING:
            return None
        filters = []
        if isinstance(value, str):
            try:
                filters = list(parse(value))
            except FilterError as exc:
                self.problem(key, str(exc))
                return None
        elif isinstance(value, list):
            for i, item in enumerate(value):
                try:
                    filters += filters_of_table(item, "filter")
                except FilterError as exc:
                    self.problem(key + (i,), str(exc).removeprefix("filter: "))
        else:
            self.problem(
                key, f'must be a filtergraph string ("hue=shift_deg=30") or an array of tables, got {_what(value)}'
            )
            return None
        # A filter's file (a paper texture) is relative to the recipe's folder, as every path.
        return with_paths(Chain(filters), self.path) if filters else None

    def settings(self, data: dict, values: dict) -> str | None:
        """``[render]`` and ``[output]`` into ``values``; the output path."""
        output = None
        for name in ("render", "output"):
            table = self.table(data, (name,))
            valid = tuple(s.name for s in SETTINGS if s.table == name)
            valid = (OUTPUT_PATH_KEY, *valid) if name == "output" else valid
            self.keys(table, (name,), valid, f"[{name}]")
            for s in SETTINGS:
                if (
                    s.table == name
                    and (got := self.value(table, (name, s.name), s.kind, low=s.low, high=s.high)) is not MISSING
                ):
                    values[s.name] = got
            if name == "output" and (got := self.value(table, (name, OUTPUT_PATH_KEY), "path")) is not MISSING:
                output = got
        return output

    def inputs(self, data: dict, values: dict):
        """The ``[inputs]`` table: a function of the options that makes the :class:`Inputs`."""
        key: Key = ("inputs",)
        table = self.table(data, key, required=True)
        if not table:
            return None
        if "paintings" in table:
            return self._ramp(table, key, values)
        if "light" in table or "light_group" in table:
            return self._lights(table, key, values)
        self.keys(table, key, _THREE_KEYS, "[inputs] (T0, T1, W)")
        t0, t1, w = (self.value(table, key + (label,), "path", required=True) for label in ("T0", "T1", "W"))
        for name in INPUT_FIELDS[:-1]:
            if (got := self.value(table, key + (name,), "str")) is not MISSING:
                values[name] = got
        values["chain"] = self.chain(table, key + ("chain",))
        return lambda opts: three_inputs(t0, t1, w, opts)

    def _lights(self, table: dict, key: Key, values: dict):
        self.keys(table, key, _LIGHTS_KEYS, "[inputs] with [[inputs.light]]")
        t0 = self.value(table, key + ("T0",), "path", required=True)
        for name in ("t0_layer", "t0_colorspace"):
            if (got := self.value(table, key + (name,), "str")) is not MISSING:
                values[name] = got
        tables = table.get("light", [])
        if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
            self.problem(key + ("light",), "must be one or more [[inputs.light]] tables")
            return None
        lights: list[Light] = []
        names: set[str] = set()
        for i, light in enumerate(tables):
            at = key + ("light", i)
            self.keys(light, at, LIGHT_KEYS, "[[inputs.light]]")
            name = self.value(light, at + ("name",), "str", required=True)
            if name is not MISSING and (not name or name in names):
                self.problem(at + ("name",), f"{name!r}: each light needs a name of its own")
            names.add(name)
            fields = {k: self.value(light, at + (k,), "path", required=True) for k in ("painting", "weight")}
            for k in LIGHT_KEYS[4:]:
                if (got := self.value(light, at + (k,), "str")) is not MISSING:
                    fields[k] = got
            lights.append(Light(name=name, chain=self.chain(light, at + ("chain",)), **fields))
        if "light_group" in table:
            for light in self._light_group(self.table(table, key + ("light_group",)), key + ("light_group",)):
                if light.name in names:
                    self.problem(key + ("light_group",), f"gives a light {light.name!r}, named in [[inputs.light]] too")
                lights.append(light)
        if not lights and not self.found:
            self.problem(key, "names no light: give [[inputs.light]] tables or an [inputs.light_group]")
        return lambda opts: light_inputs(t0, lights, opts)

    def _light_group(self, table: dict, key: Key) -> list[Light]:
        """The lights of one multilayer weight render, one per layer matching a glob (read from
        its first frame's header)."""
        self.keys(table, key, _GROUP_KEYS, "[inputs.light_group]")
        w = self.value(table, key + ("weight",), "path", required=True)
        glob = self.value(table, key + ("layers",), "str", required=True)
        template = self.value(table, key + ("paintings",), "path", required=True)
        given = self.table(table, key + ("chains",))
        chains = {name: self.chain(given, key + ("chains", name)) for name in given}
        if MISSING in (w, glob, template):
            return []
        try:
            return light_group_lights(w, glob, template, chains={k: v for k, v in chains.items() if v})
        except BaryCompError as exc:
            self.problem(key, str(exc))
            return []

    def _ramp(self, table: dict, key: Key, values: dict):
        self.keys(table, key, _RAMP_KEYS, "[inputs] of a ramp (paintings)")
        paintings = table["paintings"]
        at = key + ("paintings",)
        if (
            not isinstance(paintings, list)
            or len(paintings) < 2
            or not all(isinstance(p, str) and p for p in paintings)
        ):
            self.problem(at, f"must be an array of two or more paths, got {_what(paintings)} {_shown(paintings)}")
            return None
        w = self.value(table, key + ("W",), "path", required=True)
        for name in ("w_layer", "w_colorspace"):
            if (got := self.value(table, key + (name,), "str")) is not MISSING:
                values[name] = got
        values["chain"] = self.chain(table, key + ("chain",))
        count = len(paintings)
        knots = even_knots(count)
        given = table.get("knots", MISSING)
        if given is not MISSING:
            numbers = isinstance(given, list) and all(
                isinstance(k, (int, float)) and not isinstance(k, bool) for k in given
            )
            if not numbers or len(given) != count:
                self.problem(
                    key + ("knots",), f"must be an array of {count} numbers (one per painting), got {_shown(given)}"
                )
            elif any(b <= a for a, b in zip(given, given[1:], strict=False)):
                self.problem(key + ("knots",), f"must increase from each painting to the next, got {_shown(given)}")
            else:
                knots = tuple(float(k) for k in given)
        basis = self.value(table, key + ("basis",), RampBasis)
        ramp = Ramp(knots, RampBasis.linear if basis is MISSING else basis)
        files = [self.path(p) for p in paintings]
        return lambda opts: ramp_inputs(files, w, ramp, opts)


def _shown(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def loads_recipe(text: str, source: str = "<recipe>", *, folder: str | os.PathLike = ".") -> Recipe:
    """Parse recipe text; errors name ``source``; relative paths are relative to ``folder``."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"not a valid TOML recipe: {exc}", path=source) from None
    if "scene" in data:
        raise UsageError("this recipe names a scene ([scene]): bary-comp scene RECIPE renders it", path=source)
    reader = Reader(text, os.path.abspath(folder))
    reader.keys(data, (), _TOP_KEYS, "top-level")
    version = data.get("version", FORMAT_VERSION)
    if isinstance(version, bool) or version != FORMAT_VERSION:
        reader.problem(("version",), f"{version!r} is not supported; valid: {FORMAT_VERSION}")
    values: dict[str, Any] = {}
    make_inputs = reader.inputs(data, values)
    output = reader.settings(data, values)
    if reader.problems:
        _raise(reader.problems, source)
    assert make_inputs is not None, "a recipe without inputs has a problem recorded"
    options = RenderOptions(**values)
    inputs: Inputs = make_inputs(options)
    return Recipe(inputs, options, output)


def _raise(problems: list[str], source: str) -> None:
    if len(problems) == 1:
        error = UsageError(problems[0], path=source)
    else:
        error = UsageError(f"{len(problems)} problems in the recipe:\n  " + "\n  ".join(problems), path=source)
    error.problems = [UsageError(p, path=source) for p in problems]
    raise error


def load_recipe(path: str | os.PathLike) -> Recipe:
    """Read a recipe file (relative paths in it are relative to its folder)."""
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise UsageError(f"cannot read the recipe ({exc.strerror or exc})", path=path) from None
    try:
        text = raw.decode("utf-8-sig")  # editors on Windows start UTF-8 files with a BOM
    except UnicodeDecodeError:
        raise UsageError("the recipe is not UTF-8 text", path=path) from None
    return loads_recipe(text, os.fspath(path), folder=os.path.dirname(os.path.abspath(path)))
