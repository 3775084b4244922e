"""Which channels of a file are an input's colour and alpha.

Without ``--*-layer``: R, G, B (and A) of the first part (of a multi-part file: of its part
named ``rgba``/``beauty``/``Combined``, else of its first part); else its Y (grey, and A); else a
lone channel; else, in a multi-layer part without plain channels, its beauty layer
(``Combined``, ``beauty``, ``rgba``) or its first layer with colour. With a layer name: the EXR
part of that name, or the channels ``NAME.R``/``NAME.G``/``NAME.B`` (``NAME.A``, ``NAME.Y``)
of a multi-layer part, or else the one channel of that full name (``Z``,
``ViewLayer.Depth.Z``), or else the one layer that is ``NAME`` under a view layer
(``Combined_key`` for Blender's ``ViewLayer.Combined_key``). A layer of ``X``, ``Y``, ``Z`` channels (normals, positions) gives three
channels in that order, never its ``Y`` alone as grey. Other channels (Cryptomatte, AOVs) are
not read. Deep images are refused.
"""

from __future__ import annotations

from dataclasses import dataclass

from bary_comp.errors import InputError
from bary_comp.io.probe import ImageProps, Part

_BEAUTY = {"combined", "beauty", "rgba", "rgb", "color", "colour"}


@dataclass(frozen=True)
class Selection:
    """Channels to read from one part: 1 or 3 colour channels and an optional alpha."""

    part: int
    colour: tuple[int, ...]
    alpha: int | None
    names: tuple[str, ...]
    integer_ids: bool  # 32-bit unsigned channels: values are taken as stored, not normalised

    @property
    def indices(self) -> tuple[int, ...]:
        return self.colour + (() if self.alpha is None else (self.alpha,))


def base_name(channel: str) -> str:
    """A channel's name without its layer: ``ViewLayer.Combined.R`` -> ``R``."""
    return channel.rsplit(".", 1)[-1]


def layers_of(props: ImageProps) -> list[str]:
    """Names a user can pass as a layer: part names and channel prefixes."""
    names = [p.name for p in props.parts if p.name]
    for part in props.parts:
        for channel in part.channels:
            if "." in channel:
                prefix = channel.rsplit(".", 1)[0]
                if prefix not in names:
                    names.append(prefix)
    return names


def _pick(part: Part, prefix: str) -> tuple[tuple[int, ...], int | None] | None:
    by_name: dict[str, int] = {}
    for index, channel in enumerate(part.channels):
        if prefix and not channel.startswith(prefix):
            continue
        rest = channel[len(prefix) :]
        if "." in rest:
            continue
        by_name.setdefault(rest.upper(), index)
    alpha = by_name.get("A", by_name.get("ALPHA"))
    if all(c in by_name for c in "RGB"):
        return (by_name["R"], by_name["G"], by_name["B"]), alpha
    if all(c in by_name for c in "XYZ"):  # a vector pass: its Y is no luminance
        return (by_name["X"], by_name["Y"], by_name["Z"]), alpha
    for grey in ("Y", "L", "LUMINANCE", "V"):
        if grey in by_name and not (grey == "V" and "U" in by_name):  # U, V: texture or motion vectors
            return (by_name[grey],), alpha
    others = [i for n, i in by_name.items() if n not in ("A", "ALPHA")]
    if len(others) == 1:
        return (others[0],), alpha
    if not others and alpha is not None:
        return (alpha,), None
    return None


def select_channels(props: ImageProps, layer: str | None, *, label: str) -> Selection:
    if any(p.deep for p in props.parts):
        raise InputError(
            f"{label}: deep images are not supported; flatten it first (e.g. oiiotool --flatten)", path=props.path
        )
    choices: list[tuple[Part, str]] = []
    if layer:
        named = [p for p in props.parts if p.name == layer]
        choices = [(p, prefix) for p in named for prefix in (layer + ".", "")]
        choices += [
            (p, layer + ".")
            for p in props.parts
            if p not in named and any(c.startswith(layer + ".") for c in p.channels)
        ]
        if not choices:
            if not any(layer in p.channels for p in props.parts):
                full = _view_layer_name(props, layer, label)
                if full is not None:
                    return select_channels(props, full, label=label)
            return _one_channel(props, layer, label)
    else:
        # The beauty part's (else the first part's) plain R, G, B; else (a multi-layer part with
        # no plain channels, such as Blender's "ViewLayer.Combined.R") its beauty layer, else its
        # first layer with colour.
        part = next((p for p in props.parts if p.name.lower() in _BEAUTY), props.parts[0])
        prefixes = list(dict.fromkeys(c.rsplit(".", 1)[0] + "." for c in part.channels if "." in c))
        beauty = [p for p in prefixes if p.rstrip(".").rsplit(".", 1)[-1].lower() in _BEAUTY]
        choices = [(part, "")] + [(part, p) for p in beauty + [p for p in prefixes if p not in beauty]]
    for part, prefix in choices:
        picked = _pick(part, prefix)
        if picked is None:
            continue
        colour, alpha = picked
        return _selection(part, colour, alpha)
    part, prefix = choices[0]
    shown = [c for c in part.channels if c.startswith(prefix)] or list(part.channels)
    where = f" in layer {layer!r}" if layer else ""
    raise InputError(
        f"{label}: unsupported channel layout{where}: {', '.join(shown)}; "
        "expected R,G,B[,A], X,Y,Z, Y[,A] or one channel (pick a layer with --t0-layer/--t1-layer/--w-layer)",
        path=props.path,
    )


def _selection(part: Part, colour: tuple[int, ...], alpha: int | None) -> Selection:
    indices = colour + (() if alpha is None else (alpha,))
    types = {part.channel_types[i] if i < len(part.channel_types) else part.channel_types[0] for i in indices}
    return Selection(
        part=part.index,
        colour=colour,
        alpha=alpha,
        names=tuple(part.channels[i] for i in indices),
        integer_ids=types == {"uint"} or types == {"uint32"},
    )


def _view_layer_name(props: ImageProps, short: str, label: str) -> str | None:
    """The full name of the one layer that is ``short`` under a view layer (``Combined_key``:
    ``ViewLayer.Combined_key``), None when no layer is; two view layers holding it are an error
    (which one is meant cannot be guessed)."""
    full = [name for name in layers_of(props) if name.endswith("." + short)]
    if len(full) > 1:
        raise InputError(
            f"{label}: layer {short!r} is ambiguous: {', '.join(full)}; name one of them in full", path=props.path
        )
    return full[0] if full else None


def _one_channel(props: ImageProps, name: str, label: str) -> Selection:
    """The channel called ``name`` (a depth ``Z``), for a layer name that names no layer."""
    for part in props.parts:
        if name in part.channels:
            return _selection(part, (part.channels.index(name),), None)
    available = ", ".join(layers_of(props)) or "none (one layer only)"
    raise InputError(f"{label}: no layer, part or channel named {name!r}; layers: {available}", path=props.path)
