"""Parameter metadata, declared once per field and used by validation, parsing and listing.

A filter field is declared with :func:`param`::

    shift_deg: float = param(30.0, "hue rotation", unit="deg", range=(-720.0, 720.0))

The metadata (type, unit, default, range or choices, one-line doc) lives in the dataclass field;
:class:`ParamFilter` validates every field against it in ``__post_init__``, the parser converts
option text with it, and the listing prints it.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from typing import Any, ClassVar

import numpy as np

from .base import Filter, FrameContext
from .errors import FilterError

#: Parameter types: Python ``float``/``int``/``bool``, ``str`` with fixed choices,
#: ``floats`` (a tuple of floats, written ``0.0/0.5/1.0`` in a filtergraph) and ``path`` (a file
#: name, ``""`` for none).
PARAM_TYPES = ("float", "int", "bool", "str", "floats", "path")
#: Characters a ``path`` cannot hold: they separate filters and options in a filtergraph.
PATH_FORBIDDEN = ",:=\n"

_FLOAT_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z")
_INT_RE = re.compile(r"[+-]?\d{1,19}\Z")
_TRUE = ("true", "yes", "on", "1")
_FALSE = ("false", "no", "off", "0")
#: Separator of the items of a ``floats`` value in a filtergraph.
LIST_SEP = "/"


@dataclass(frozen=True)
class Param:
    """What a filter option is: type, default, unit, valid range or choices, and a doc line."""

    type: str
    default: Any
    doc: str
    unit: str = ""
    range: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None
    length: tuple[int, int] | None = None  # item count bounds, ``floats`` only
    name: str = ""

    def expected(self) -> str:
        """What a valid value is, in words (used in error messages and the listing)."""
        unit = f" {self.unit}" if self.unit else ""
        if self.type == "str":
            return "one of " + ", ".join(self.choices or ())
        if self.type == "bool":
            return "true or false"
        if self.type == "path":
            return "a file name without ',', ':' or '=' (empty: none)"
        if self.type == "floats":
            nlo, nhi = self.length or (1, 64)
            rlo, rhi = self.range or (-math.inf, math.inf)
            return f"{nlo} to {nhi} finite numbers in [{rlo!r}, {rhi!r}]{unit} separated by '{LIST_SEP}'"
        lo, hi = self.range or (-math.inf, math.inf)
        kind = "an integer" if self.type == "int" else "a finite number"
        return f"{kind} in [{lo!r}, {hi!r}]{unit}"

    def describe(self) -> dict:
        """JSON-able description of this parameter."""
        default = list(self.default) if self.type == "floats" else self.default
        return {
            "name": self.name,
            "type": self.type,
            "unit": self.unit,
            "default": default,
            "range": list(self.range) if self.range is not None else None,
            "choices": list(self.choices) if self.choices is not None else None,
            "length": list(self.length) if self.length is not None else None,
            "doc": self.doc,
        }


def param(
    default: Any,
    doc: str,
    *,
    unit: str = "",
    range: tuple[float, float] | None = None,  # noqa: A002 - the natural name
    choices: tuple[str, ...] | None = None,
    length: tuple[int, int] | None = None,
    path: bool = False,
) -> Any:
    """Declare a filter field with its metadata (returns a ``dataclasses.field``)."""
    if isinstance(default, bool):
        kind = "bool"
    elif isinstance(default, int):
        kind = "int"
    elif isinstance(default, float):
        kind = "float"
    elif isinstance(default, str) and path:
        kind = "path"
    elif isinstance(default, str):
        kind = "str"
        if not choices or default not in choices:
            raise TypeError("a str parameter needs choices that include its default")
    elif isinstance(default, tuple):
        kind = "floats"
        default = tuple(float(x) for x in default)
    else:
        raise TypeError(f"unsupported parameter default {default!r}")
    if kind in ("int", "float", "floats") and range is None:
        raise TypeError("numeric parameters need a bounded range")
    spec = Param(kind, default, doc, unit, range, tuple(choices) if choices else None, length)
    return dataclasses.field(default=default, metadata={"param": spec})


def _params_of(cls: type) -> tuple[Param, ...]:
    """The parameters of a filter class, in field order, with their names filled in."""
    out = []
    for f in dataclasses.fields(cls):
        spec = f.metadata.get("param")
        if spec is not None:
            out.append(dataclasses.replace(spec, name=f.name))
    return tuple(out)


# Typed as a plain callable: mypy takes a frozen dataclass's class object for unhashable.
params_of: Callable[[type], tuple[Param, ...]] = cache(_params_of)


def param_map(cls: type) -> dict[str, Param]:
    return {p.name: p for p in params_of(cls)}


def _bad(fname: str, p: Param, shown: str, why: str = "") -> FilterError:
    why = f" ({why})" if why else ""
    return FilterError(f"{fname}: option {p.name}={shown} is invalid{why}; expected {p.expected()}")


def _shown(value: Any) -> str:
    try:
        text = repr(value)
    except Exception:  # pragma: no cover - a hostile __repr__
        text = f"<{type(value).__name__}>"
    return text if len(text) <= 60 else text[:57] + "..."


def _check_number(fname: str, p: Param, value: Any, shown: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise _bad(fname, p, shown, f"got {type(value).__name__}")
    try:
        x = float(value)
    except (OverflowError, ValueError, TypeError):
        raise _bad(fname, p, shown) from None
    if not math.isfinite(x):
        raise _bad(fname, p, shown, "not finite")
    lo, hi = p.range  # type: ignore[misc]
    if not lo <= x <= hi:
        raise _bad(fname, p, shown, "out of range")
    return x


def check_value(fname: str, p: Param, value: Any, shown: str | None = None) -> Any:
    """Validate one option value and return its canonical form (float, int, str, bool, tuple)."""
    shown = _shown(value) if shown is None else shown
    if p.type == "float":
        return _check_number(fname, p, value, shown)
    if p.type == "int":
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
            raise _bad(fname, p, shown, f"got {type(value).__name__}")
        x = int(value)
        lo, hi = p.range  # type: ignore[misc]
        if not lo <= x <= hi:
            raise _bad(fname, p, shown, "out of range")
        return x
    if p.type == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise _bad(fname, p, shown, f"got {type(value).__name__}")
        return bool(value)
    if p.type == "str":
        if not isinstance(value, str) or value not in (p.choices or ()):
            raise _bad(fname, p, shown)
        return value
    if p.type == "path":
        if not isinstance(value, str):
            raise _bad(fname, p, shown, f"got {type(value).__name__}")
        if any(ch in value for ch in PATH_FORBIDDEN) or value != value.strip():
            raise _bad(fname, p, shown)
        return value
    # floats
    if isinstance(value, np.ndarray):
        value = value.tolist() if value.ndim == 1 else None
    if not isinstance(value, (tuple, list)):
        raise _bad(fname, p, shown, f"got {type(value).__name__}")
    lo, hi = p.length or (1, 64)
    if not lo <= len(value) <= hi:
        raise _bad(fname, p, shown, f"{len(value)} items")
    return tuple(_check_number(fname, p, v, shown) for v in value)


def _text_number(fname: str, p: Param, text: str, regex: re.Pattern) -> float:
    if not regex.match(text):
        raise _bad(fname, p, repr(text), "not a number" if regex is _FLOAT_RE else "not an integer")
    try:
        return float(text) if regex is _FLOAT_RE else int(text)
    except (ValueError, OverflowError):  # pragma: no cover - regex rules these out
        raise _bad(fname, p, repr(text)) from None


def value_from_text(fname: str, p: Param, text: str) -> Any:
    """Convert option text from a filtergraph to a validated value."""
    text = text.strip()
    if p.type == "float":
        value: Any = _text_number(fname, p, text, _FLOAT_RE)
    elif p.type == "int":
        value = _text_number(fname, p, text, _INT_RE)
    elif p.type == "bool":
        low = text.lower()
        if low not in _TRUE + _FALSE:
            raise _bad(fname, p, repr(text))
        value = low in _TRUE
    elif p.type in ("str", "path"):
        value = text
    else:
        value = tuple(_text_number(fname, p, t.strip(), _FLOAT_RE) for t in text.split(LIST_SEP))
    return check_value(fname, p, value, shown=repr(text))


def value_to_text(p: Param, value: Any) -> str:
    """Canonical filtergraph text of a value (floats as ``repr``, so they round-trip exactly)."""
    if p.type == "float":
        return repr(float(value))
    if p.type == "bool":
        return "true" if value else "false"
    if p.type == "floats":
        return LIST_SEP.join(repr(float(v)) for v in value)
    return str(value)


def prepare_w(fname: str, w: Any) -> np.ndarray:
    """Check W's type and shape; return it as float32 (no copy when it already is).

    The dtype rule of every filter: any floating-point array is accepted (float16/32/64) and the
    result is always float32; integer, bool and complex arrays are rejected with FilterError.
    The returned array is a read-only view, so an accidental in-place write fails loudly.
    """
    if not isinstance(w, np.ndarray):
        raise FilterError(f"{fname}: W must be a numpy array, got {type(w).__name__}")
    if w.dtype.kind != "f":
        raise FilterError(f"{fname}: W must be a floating-point array (float32 preferred), got {w.dtype}")
    if w.ndim != 3 or w.shape[2] not in (1, 3) or w.shape[0] < 1 or w.shape[1] < 1:
        raise FilterError(f"{fname}: W must be H x W x C with C in (1, 3), got shape {w.shape}")
    out = w.astype(np.float32, copy=False).view()
    out.flags.writeable = False
    return out


class ParamFilter(Filter):
    """A filter whose fields are declared with :func:`param`.

    Subclasses are ``@dataclass(frozen=True)``, set ``name``, ``colour_space`` (where the
    operation happens, in words) and ``identity`` (the settings that leave W unchanged), and
    implement ``_apply(w, ctx)``, which gets a read-only float32 ``H x W x C`` W and runs under
    ``np.errstate(all="ignore")`` (non-finite values must not warn).
    """

    colour_space: ClassVar[str] = ""
    identity: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for p in params_of(type(self)):
            object.__setattr__(self, p.name, check_value(self.name, p, getattr(self, p.name)))
        self._check()

    def _check(self) -> None:
        """Cross-field validation; raise FilterError (see :meth:`_fail`)."""

    def _fail(self, option: str, why: str) -> FilterError:
        return FilterError(f"{self.name}: option {option}={getattr(self, option)!r} is invalid; {why}")

    def apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        w = prepare_w(self.name, w)
        with np.errstate(all="ignore"):
            out = self._apply(w, ctx)
        out = np.asarray(out)
        if out.ndim == 2:
            out = out[:, :, None]
        if out.shape != w.shape:  # pragma: no cover - a bug in a filter
            raise AssertionError(f"{self.name} returned shape {out.shape} for {w.shape}")
        if out.dtype != np.float32 or not out.flags.writeable or not out.flags.c_contiguous:
            out = np.array(out, dtype=np.float32, order="C")
        return out

    def _apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        raise NotImplementedError

    def options(self, *, all_options: bool = False) -> list[tuple[str, str]]:
        """``(name, text)`` of the options, only those off their default unless ``all_options``."""
        out = []
        for p in params_of(type(self)):
            v = getattr(self, p.name)
            if all_options or v != p.default:
                out.append((p.name, value_to_text(p, v)))
        return out

    def __str__(self) -> str:
        """Filtergraph text: ``name`` or ``name=key=value:key=value`` (non-default options)."""
        opts = self.options()
        if not opts:
            return self.name
        return self.name + "=" + ":".join(f"{k}={v}" for k, v in opts)
