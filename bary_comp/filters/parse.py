"""FFmpeg-style filtergraph text -> :class:`Chain`.

Syntax: filters separated by ``,``; a filter is ``name`` or ``name=options``; options are
separated by ``:`` and are ``key=value``, the first ones optionally by position in field order
(``hue=30``, ``blur=2:kind=box``, ``invert``). Values are typed from the fields: numbers, integers,
``true``/``false``, a choice word, or a ``/``-separated list of numbers (``ramp``). No quoting is
needed (no value contains ``,``, ``:`` or ``=``). Preset names work as filters and expand to
their chains. The empty string is the empty chain. Anything invalid is a FilterError that says
what is valid; no other exception escapes :func:`parse`.
"""

from __future__ import annotations

from .chain import Chain
from .errors import FilterError
from .params import param_map, params_of, value_from_text
from .presets import PRESETS
from .registry import REGISTRY


def _short(text: str, limit: int = 40) -> str:
    return repr(text if len(text) <= limit else text[: limit - 3] + "...")


def _valid_names() -> str:
    return f"filters: {', '.join(REGISTRY)}; presets: {', '.join(PRESETS)}"


def parse_filter(part: str, position: int = 1) -> list:
    """One ``name[=options]`` item -> the filters it stands for (a preset gives several)."""
    name, sep, opts = part.partition("=")
    name = name.strip()
    if name in PRESETS:
        if sep:
            raise FilterError(f"preset {name} takes no options (got {_short(opts)})")
        return list(PRESETS[name])
    cls = REGISTRY.get(name)
    if cls is None:
        what = f"unknown filter {_short(name)}" if name else f"missing filter name at filter {position}"
        raise FilterError(f"{what}; valid {_valid_names()}")
    kwargs: dict = {}
    if sep:
        ps = params_of(cls)
        pmap = param_map(cls)
        valid = ", ".join(pmap) or "none"
        if not opts.strip():
            raise FilterError(f"{name}: empty option list after '='; options: {valid}")
        keyword_seen = False
        for i, item in enumerate(opts.split(":")):
            key, eq, value = item.partition("=")
            if eq:
                key = key.strip()
                keyword_seen = True
                if key not in pmap:
                    raise FilterError(f"{name}: unknown option {_short(key)}; options: {valid}")
                p = pmap[key]
            else:
                if keyword_seen:
                    raise FilterError(
                        f"{name}: positional value {_short(item)} after key=value options; "
                        f"write key=value (options: {valid})"
                    )
                if i >= len(ps):
                    raise FilterError(
                        f"{name}: too many positional values ({_short(item)} is number {i + 1}); options: {valid}"
                    )
                p, value = ps[i], key
            if p.name in kwargs:
                raise FilterError(f"{name}: option {p.name} given twice")
            kwargs[p.name] = value_from_text(name, p, value)
    return [cls(**kwargs)]


def parse(text: str) -> Chain:
    """Parse a filtergraph such as ``"hue=30,blur=sigma_px=2:kind=guided,invert"``."""
    if not isinstance(text, str):
        raise FilterError(f"a filtergraph must be a str, got {type(text).__name__}")
    if not text.strip():
        return Chain()
    filters = []
    for position, part in enumerate(text.split(","), 1):
        if not part.strip():
            raise FilterError(f"empty filter at position {position} in {_short(text)}; {_valid_names()}")
        filters.extend(parse_filter(part, position))
    return Chain(filters)
