"""Writing a recipe: TOML text that :func:`bary_comp.recipe.read.loads_recipe` reads back to
the same :class:`Recipe`.

Only settings off their defaults are written. A W chain is written as its filtergraph
(``parse(str(chain)) == chain``). :func:`save_recipe` writes the paths inside the recipe's
folder relative to it, so that a shot folder can move; other paths stay absolute.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence

from bary_comp.io.tempfiles import write_atomic
from bary_comp.pipeline.inputs import Inputs, InputSpec
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe.model import (
    FORMAT_VERSION,
    MARKER,
    OUTPUT_PATH_KEY,
    SETTINGS,
    Recipe,
    normal_chain,
    with_paths,
)

_DEFAULTS = RenderOptions()


def toml_string(text: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped."""
    out = ['"']
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append({"\n": "\\n", "\t": "\\t", "\r": "\\r"}.get(ch, f"\\u{ord(ch):04x}"))
        else:
            out.append(ch)
    return "".join(out) + '"'


def toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)  # inf, -inf and nan are TOML too
    if isinstance(value, str):
        return toml_string(str(value))
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {type(value).__name__}")


def toml_pairs(pairs: Sequence[tuple[str, object]]) -> list[str]:
    return [f"{k} = {toml_value(v)}" for k, v in pairs if v is not None]


def _chain_text(chain, path: Callable[[str], str]) -> str | None:
    found = with_paths(normal_chain(chain), path)
    return None if found is None else str(found)


def _input_lines(inputs: Inputs, path: Callable[[str], str]) -> list[str]:
    base, paintings, weights = inputs.base, inputs.paintings, inputs.weights
    if inputs.ramp is not None:
        (w,) = weights
        return toml_pairs(
            [
                ("paintings", [path(s.path) for s in (base, *paintings)]),
                ("knots", [float(k) for k in inputs.ramp.knots]),
                ("basis", str(inputs.ramp.basis)),
                ("W", path(w.path)),
                ("w_layer", w.layer),
                ("w_colorspace", w.colorspace),
                ("chain", _chain_text(w.chain, path)),
            ]
        )
    head = [("T0", path(base.path)), ("t0_layer", base.layer), ("t0_colorspace", base.colorspace)]
    if any(s.light is not None for s in weights):
        lines = toml_pairs(head)
        for painting, weight in zip(paintings, weights, strict=True):
            lines += ["", "[[inputs.light]]", *_light_lines(painting, weight, path)]
        return lines
    ((t1,), (w,)) = paintings, weights
    return toml_pairs(
        [
            *head[:1],
            ("T1", path(t1.path)),
            ("W", path(w.path)),
            *head[1:],
            ("t1_layer", t1.layer),
            ("w_layer", w.layer),
            ("t1_colorspace", t1.colorspace),
            ("w_colorspace", w.colorspace),
            ("chain", _chain_text(w.chain, path)),
        ]
    )


def _light_lines(painting: InputSpec, weight: InputSpec, path: Callable[[str], str]) -> list[str]:
    return toml_pairs(
        [
            ("name", weight.light),
            ("painting", path(painting.path)),
            ("weight", path(weight.path)),
            ("chain", _chain_text(weight.chain, path)),
            ("painting_layer", painting.layer),
            ("weight_layer", weight.layer),
            ("painting_colorspace", painting.colorspace),
            ("weight_colorspace", weight.colorspace),
        ]
    )


def recipe_toml(recipe: Recipe, *, folder: str | os.PathLike | None = None) -> str:
    """The recipe's TOML text. With ``folder``, paths inside it are written relative to it
    (and relative paths of ``recipe``, relative to the working directory, are made so)."""

    path = relative_to(folder)
    lines = [f"{MARKER}: bary-comp render THIS_FILE renders it", f"version = {FORMAT_VERSION}", "", "[inputs]"]
    lines += _input_lines(recipe.inputs, path)
    lines += settings_lines(recipe.options, recipe.output, path)
    return "\n".join(lines) + "\n"


def relative_to(folder: str | os.PathLike | None) -> Callable[[str], str]:
    """A path as a recipe in ``folder`` writes it: relative when inside the folder (``None``: as given)."""

    def path(p: str) -> str:
        if folder is None:
            return p
        found, root = os.path.abspath(p), os.path.abspath(folder)
        inside = os.path.commonpath([found, root]) == root and found != root
        return os.path.relpath(found, root) if inside else found

    return path


def settings_lines(opts: RenderOptions, output: str | None, path: Callable[[str], str]) -> list[str]:
    """The ``[render]`` and ``[output]`` tables: the output path and the settings off their defaults."""
    lines: list[str] = []
    for table in ("render", "output"):
        pairs: list[tuple[str, object]] = []
        if table == "output" and output is not None:
            pairs.append((OUTPUT_PATH_KEY, path(output)))
        for s in SETTINGS:
            value = getattr(opts, s.name)
            if s.table == table and value != getattr(_DEFAULTS, s.name):
                pairs.append((s.name, plain_value(value, s.kind, path)))
        if body := toml_pairs(pairs):
            lines += ["", f"[{table}]", *body]
    return lines


def plain_value(value: object, kind: type | str, path: Callable[[str], str]) -> object:
    """A setting's value as written: paths rebased, numbers of float settings as floats (the API
    takes ``fps=24``, the command line gives 24.0: one text), enum members as their strings,
    frame sequences as lists."""
    if value is None:
        return None
    if kind == "path":
        return path(str(value))
    if kind == "float" and isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        return str(value)
    if isinstance(value, (tuple, list)):
        return list(value)
    return value


def save_recipe(recipe: Recipe, path: str | os.PathLike) -> None:
    """Write ``recipe`` to ``path`` (atomically), paths inside its folder relative to it."""
    folder = os.path.dirname(os.path.abspath(path))
    write_atomic(os.fspath(path), recipe_toml(recipe, folder=folder).encode("utf-8"))
