"""TOML chain files: data only (``tomllib``), never evaluated.

Format::

    version = 1

    [[filter]]
    name = "hue"
    shift_deg = 30.0
    space = "oklch"

    [[filter]]
    name = "soft"        # a preset: no other keys

Each ``[[filter]]`` table has a ``name`` (a filter or a preset) and the filter's options as
TOML values of the option's type (a number, an integer, a string choice, a boolean, an array
of numbers). Unknown keys, wrong types and invalid values are FilterErrors naming the file.
:func:`dumps_chain` writes every option, so a file says everything about the chain.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path

from .base import Filter
from .chain import Chain
from .errors import FilterError
from .params import param_map, params_of
from .presets import PRESETS
from .registry import REGISTRY

FORMAT_VERSION = 1
_TOP_KEYS = ("version", "filter")


def _toml_value(p, value) -> str:
    if p.type == "float":
        return repr(float(value))
    if p.type == "int":
        return str(int(value))
    if p.type == "bool":
        return "true" if value else "false"
    if p.type in ("str", "path"):
        return json.dumps(value)
    return "[" + ", ".join(repr(float(v)) for v in value) + "]"


def dumps_chain(chain: Chain) -> str:
    """TOML text of ``chain`` (every option written)."""
    lines = [f"version = {FORMAT_VERSION}"]
    for f in Chain(chain):
        lines += ["", "[[filter]]", f"name = {json.dumps(f.name)}"]
        for p in params_of(type(f)):
            lines.append(f"{p.name} = {_toml_value(p, getattr(f, p.name))}")
    return "\n".join(lines) + "\n"


def loads_chain(text: str, source: str = "<string>") -> Chain:
    """Parse chain-file text; errors name ``source``."""
    import tomllib

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise FilterError(f"{source}: not a valid TOML chain file: {exc}") from None
    extra = sorted(set(data) - set(_TOP_KEYS))
    if extra:
        raise FilterError(f"{source}: unknown top-level key(s) {', '.join(map(repr, extra))}; valid: version, filter")
    version = data.get("version", FORMAT_VERSION)
    if isinstance(version, bool) or version != FORMAT_VERSION:
        raise FilterError(f"{source}: version = {version!r} is not supported; valid: {FORMAT_VERSION}")
    tables = data.get("filter", [])
    if not isinstance(tables, list):
        raise FilterError(f"{source}: 'filter' must be an array of tables ([[filter]]), got {type(tables).__name__}")
    filters: list[Filter] = []
    for i, table in enumerate(tables, 1):
        filters.extend(filters_of_table(table, f"{source}: filter #{i}"))
    return Chain(filters)


def filters_of_table(table: object, where: str) -> list[Filter]:
    """The filters of one ``[[filter]]`` table (a preset gives several); errors begin with ``where``."""
    if not isinstance(table, dict):
        raise FilterError(f"{where}: must be a table ([[filter]]), got {type(table).__name__}")
    name = table.get("name")
    if not isinstance(name, str):
        raise FilterError(f'{where}: needs name = "<filter or preset>", got {name!r}')
    if name in PRESETS:
        others = sorted(k for k in table if k != "name")
        if others:
            raise FilterError(f"{where} (preset {name}): presets take no options, got {', '.join(others)}")
        return list(PRESETS[name])
    cls = REGISTRY.get(name)
    if cls is None:
        shown = repr(name if len(name) <= 40 else name[:37] + "...")
        raise FilterError(
            f"{where}: unknown filter {shown}; filters: {', '.join(REGISTRY)}; presets: {', '.join(PRESETS)}"
        )
    pmap = param_map(cls)
    kwargs = {}
    for key, value in table.items():
        if key == "name":
            continue
        if key not in pmap:
            raise FilterError(f"{where} ({name}): unknown option {key!r}; options: {', '.join(pmap) or 'none'}")
        kwargs[key] = value
    try:
        return [cls(**kwargs)]
    except FilterError as exc:
        raise FilterError(f"{where}: {exc}") from None


def load_chain(path: str | os.PathLike) -> Chain:
    """Read a TOML chain file."""
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise FilterError(f"{path}: cannot read chain file: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise FilterError(f"{path}: chain file is not UTF-8 text") from None
    return loads_chain(text, str(path))


def save_chain(chain: Chain, path: str | os.PathLike) -> None:
    """Write ``chain`` as TOML, atomically (a temporary file in the same folder, then rename)."""
    text = dumps_chain(chain)
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        try:
            mode = path.stat().st_mode & 0o777
        except OSError:
            mode = 0o644
        os.chmod(tmp, mode)
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
