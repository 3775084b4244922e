"""What filters and presets there are: JSON-able descriptions and the human listing."""

from __future__ import annotations

import inspect

from .params import params_of
from .presets import PRESET_DOCS, PRESETS
from .registry import FILTER_CLASSES

SYNTAX = (
    "filtergraph: name=key=value:key=value,name2,... (first options may be given by position, "
    "e.g. hue=30,blur=2; lists as 0.0/0.5/1.0; preset names work as filters)"
)


def _summary(cls: type) -> str:
    doc = inspect.getdoc(cls) or ""
    return " ".join(doc.split("\n\n")[0].split()).replace("``", "")


def describe() -> list[dict]:
    """One JSON-able dict per filter: name, summary, colour space, identity, params."""
    return [
        {
            "name": cls.name,
            "class": cls.__name__,
            "summary": _summary(cls),
            "colour_space": cls.colour_space,
            "identity": cls.identity,
            "temporal": "radius_frames" in {p.name for p in params_of(cls)},
            "params": [p.describe() for p in params_of(cls)],
        }
        for cls in FILTER_CLASSES
    ]


def describe_presets() -> list[dict]:
    return [
        {"name": name, "summary": PRESET_DOCS.get(name, ""), "chain": str(chain)} for name, chain in PRESETS.items()
    ]


def describe_all() -> dict:
    """JSON-able dict of everything: ``{"syntax", "filters", "presets"}``."""
    return {"syntax": SYNTAX, "filters": describe(), "presets": describe_presets()}


def _valid(p: dict) -> str:
    if p["choices"] is not None:
        return "|".join(p["choices"])
    if p["type"] == "bool":
        return "true|false"
    if p["type"] == "path":
        return "file name"
    lo, hi = p["range"]
    text = f"{lo!r}..{hi!r}"
    if p["type"] == "floats":
        n0, n1 = p["length"]
        text = f"{n0}-{n1} x {text}"
    return text


def _default(p: dict) -> str:
    d = p["default"]
    if p["type"] == "floats":
        return "/".join(repr(float(x)) for x in d)
    if p["type"] == "bool":
        return "true" if d else "false"
    if p["type"] == "path":
        return d or '""'
    return repr(d) if p["type"] == "float" else str(d)


def format_listing() -> str:
    """Human-readable table of every filter, option and preset (``--list-filters``)."""
    out = ["W filters", "  " + SYNTAX, ""]
    for f in describe():
        out.append(f"{f['name']}: {f['summary']}")
        out.append(f"  space: {f['colour_space']}")
        out.append(f"  identity: {f['identity']}")
        rows = [("option", "type", "default", "valid", "unit", "")]
        rows += [(p["name"], p["type"], _default(p), _valid(p), p["unit"], p["doc"]) for p in f["params"]]
        if len(rows) > 1:
            widths = [max(len(r[i]) for r in rows) for i in range(5)]
            for r in rows:
                cells = [r[i].ljust(widths[i]) for i in range(5)]
                out.append(("    " + "  ".join(cells) + "  " + r[5]).rstrip())
        else:
            out.append("    (no options)")
        out.append("")
    out.append("presets")
    width = max(len(p["name"]) for p in describe_presets())
    for p in describe_presets():
        out.append(f"  {p['name'].ljust(width)}  {p['chain']}  ({p['summary']})")
    return "\n".join(out) + "\n"
