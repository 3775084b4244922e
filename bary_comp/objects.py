"""Per-object settings shared by the proxy and scene stages: one ``--object`` option names both.

``--object NAME:key=value:key=value`` (NAME ends at the first ``:``; a name holding a ``:`` goes
through a recipe's ``[objects."NAME"]`` table). The same keys come from custom properties on the
objects, prefixed ``bary_`` (``bary_reflection`` on a Blender object, in a glTF node's extras), so
``bary-comp proxy`` writes what it is given into its glTF and ``bary-comp scene`` reads it back.

Scene keys: ``reflection`` (k_s in [0, 1]), ``transmission`` (t in [0, 1]), ``ior`` (eta > 0),
``fresnel`` (weigh the mirror by Fresnel's term instead of a constant k_s), ``colour`` (W's diffuse
albedo, three linear values >= 0 or one grey). Proxy keys: ``shape`` (inflate, flat, ground),
``relief_px`` (> 0), ``round`` ([0, 1]), ``motion`` (none, sway, bob, ripple), ``amplitude_px``
(>= 0), ``period_frames`` (> 0).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from enum import StrEnum
from typing import Any

from bary_comp.errors import UsageError

PROPERTY_PREFIX = "bary_"


class Shape(StrEnum):
    """How a proxy object's relief is built from its mask."""

    INFLATE = "inflate"  # a smooth, rounded height over the region, zero at its outline
    FLAT = "flat"  # a plane at the object's depth
    GROUND = "ground"  # a horizontal plane the camera looks down on (water, a table)


class Motion(StrEnum):
    """A proxy object's subtle motion over the frames."""

    NONE = "none"
    SWAY = "sway"  # a rotation about the object's base, as a stem in a breeze
    BOB = "bob"  # an up-and-down translation, as a float on water
    RIPPLE = "ripple"  # travelling waves of the surface (its normals), so a reflection trembles


@dataclass(frozen=True)
class ObjectSettings:
    """What one object overrides; ``None`` keeps the default (or the value found on the object)."""

    reflection: float | None = None
    transmission: float | None = None
    ior: float | None = None
    fresnel: bool | None = None
    colour: tuple[float, float, float] | None = None
    shape: Shape | None = None
    relief_px: float | None = None
    round: float | None = None
    motion: Motion | None = None
    amplitude_px: float | None = None
    period_frames: float | None = None

    def merged(self, over: ObjectSettings) -> ObjectSettings:
        """These settings with every key ``over`` sets replaced (the command line over the file)."""
        return replace(self, **{f.name: v for f in fields(over) if (v := getattr(over, f.name)) is not None})

    def items(self) -> dict[str, Any]:
        """The keys that are set, with plain values (floats, a list for colour, strings)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            out[f.name] = (
                list(value) if isinstance(value, tuple) else str(value) if isinstance(value, StrEnum) else value
            )
        return out

    def properties(self) -> dict[str, Any]:
        """The keys that are set as custom properties (``bary_reflection`` ...)."""
        return {PROPERTY_PREFIX + k: v for k, v in self.items().items()}


KEYS = tuple(f.name for f in fields(ObjectSettings))
SCENE_KEYS = ("reflection", "transmission", "ior", "fresnel", "colour")
PROXY_KEYS = ("shape", "relief_px", "round", "motion", "amplitude_px", "period_frames")


def _number(key: str, text: Any, where: str) -> float:
    if isinstance(text, bool):
        raise UsageError(f"{where}: {key} must be a number, not {text!r}")
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise UsageError(f"{where}: {key} must be a number, not {text!r}") from None
    if not math.isfinite(value):
        raise UsageError(f"{where}: {key} must be finite, not {text!r}")
    return value


def _in_range(key: str, value: float, where: str, low: float, high: float | None, low_open: bool = False) -> float:
    below = value <= low if low_open else value < low
    if below or (high is not None and value > high):
        bound = f"in [{low:g}, {high:g}]" if high is not None else (f"> {low:g}" if low_open else f">= {low:g}")
        raise UsageError(f"{where}: {key} must be {bound}, not {value:g}")
    return value


def _flag(key: str, text: Any, where: str) -> bool:
    if isinstance(text, bool):
        return text
    if isinstance(text, int | float) and text in (0, 1):
        return bool(text)
    words = {"true": True, "yes": True, "on": True, "1": True, "false": False, "no": False, "off": False, "0": False}
    if isinstance(text, str) and text.strip().lower() in words:
        return words[text.strip().lower()]
    raise UsageError(f"{where}: {key} must be true or false, not {text!r}")


def _colour(key: str, text: Any, where: str) -> tuple[float, float, float]:
    parts = text.split(",") if isinstance(text, str) else list(text) if isinstance(text, list | tuple) else [text]
    values = [_in_range(key, _number(key, p, where), where, 0.0, None) for p in parts]
    if len(values) == 1:
        values *= 3
    if len(values) != 3:
        raise UsageError(f"{where}: {key} takes one grey or three linear values (r,g,b), not {len(values)}")
    return (values[0], values[1], values[2])


def _choice(key: str, text: Any, where: str, enum: type[StrEnum]) -> Any:
    try:
        return enum(str(text).strip().lower())
    except ValueError:
        names = ", ".join(m.value for m in enum)
        raise UsageError(f"{where}: {key} must be one of {names}, not {text!r}") from None


def _value(key: str, text: Any, where: str) -> Any:
    if key in ("reflection", "transmission", "round"):
        return _in_range(key, _number(key, text, where), where, 0.0, 1.0)
    if key in ("ior", "relief_px", "period_frames"):
        return _in_range(key, _number(key, text, where), where, 0.0, None, low_open=True)
    if key == "amplitude_px":
        return _in_range(key, _number(key, text, where), where, 0.0, None)
    if key == "fresnel":
        return _flag(key, text, where)
    if key == "colour":
        return _colour(key, text, where)
    if key == "shape":
        return _choice(key, text, where, Shape)
    return _choice(key, text, where, Motion)


def settings_of(values: Mapping[str, Any], where: str) -> ObjectSettings:
    """Settings from ``{key: value}`` (a recipe table, parsed words); ``where`` names the source in errors."""
    unknown = [k for k in values if k not in KEYS]
    if unknown:
        raise UsageError(f"{where}: unknown key {unknown[0]!r}; the keys are {', '.join(KEYS)}")
    return ObjectSettings(**{k: _value(k, v, where) for k, v in values.items()})


def parse_object_option(text: str) -> tuple[str, ObjectSettings]:
    """``NAME:key=value:...`` -> (NAME, settings). NAME ends at the first ``:``."""
    name, sep, rest = text.partition(":")
    where = f"--object {text!r}"
    if not name or not sep or not rest:
        raise UsageError(f"{where}: expected NAME:key=value[:key=value...], e.g. water:reflection=0.6")
    values: dict[str, str] = {}
    for word in rest.split(":"):
        key, eq, value = word.partition("=")
        if not eq or not key:
            raise UsageError(f"{where}: {word!r} is not key=value")
        if key in values:
            raise UsageError(f"{where}: {key} is given twice")
        values[key.strip()] = value.strip()
    return name, settings_of(values, where)


def parse_object_options(texts: list[str]) -> dict[str, ObjectSettings]:
    """Every ``--object`` of a command; one object named twice merges, the later key winning."""
    out: dict[str, ObjectSettings] = {}
    for text in texts:
        name, settings = parse_object_option(text)
        out[name] = out.get(name, ObjectSettings()).merged(settings)
    return out


def settings_from_properties(props: Mapping[str, Any], where: str) -> ObjectSettings:
    """Settings from an object's custom properties (``bary_reflection`` ...); other properties are
    the object's own business and are ignored, but a ``bary_`` key that is not ours is an error."""
    ours = {k[len(PROPERTY_PREFIX) :]: v for k, v in props.items() if k.startswith(PROPERTY_PREFIX)}
    return settings_of(ours, where)


def check_names(given: Mapping[str, object], existing: list[str], where: str) -> None:
    """An object named in ``given`` that is not in ``existing`` is an error listing the names that exist."""
    missing = [n for n in given if n not in existing]
    if missing:
        names = ", ".join(repr(n) for n in sorted(existing)) or "none"
        raise UsageError(f"{where}: no object named {missing[0]!r}; the objects are {names}")
