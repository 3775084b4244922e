"""Lights from the layers of one weight render: one light per light group.

Renderers write a render's light groups as layers of one EXR: Blender as layers of a
multilayer file (``ViewLayer.Combined_key.R``, ``ViewLayer.Combined_rim.R``), Arnold-style
renderers as ``<aov>_<group>`` (``RGBA_key.R``), others as one part per group. A glob with
one ``*`` (``Combined_*``, ``RGBA_*``) picks the layers; what the ``*`` matched names the light,
and a template (``T1_{light}/``) names its lit painting.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping

from bary_comp.errors import InputError, UsageError
from bary_comp.io.channels import layers_of
from bary_comp.io.probe import read_props
from bary_comp.io.sequence import parse_pattern, resolve_source
from bary_comp.pipeline.inputs import Light
from bary_comp.pipeline.options import ChainLike
from bary_comp.settings import DEFAULT_MAX_PIXELS


def light_group_lights(
    w_path: str,
    layer_glob: str,
    painting_template: str,
    *,
    chains: Mapping[str, ChainLike] | None = None,
    max_pixels: int = DEFAULT_MAX_PIXELS,
) -> list[Light]:
    """One :class:`Light` per layer of W's first frame whose name matches ``layer_glob``.

    The glob (``*``, ``?``, ``[...]``, exactly one ``*``) is matched against each layer's name
    without its view layer (``Combined_*`` matches ``ViewLayer.Combined_key``) and against its
    full name (``ViewLayer.Combined_*``); the light's name is what the ``*`` matched (``key``),
    and a layer where it matches nothing (``Combined`` under ``Combined*``) is no light. Each
    light's weight is ``w_path`` with ``weight_layer`` the layer's full name, its painting
    ``painting_template.format(light=name)``, its W chain ``chains[name]`` (if given). Lights
    come in the file's layer order.

    Raises InputError naming W's file when no layer matches (listing the layers it has), when
    two layers give one name, when ``chains`` names a light that no layer gives, or when
    paintings do not exist (listing each); UsageError for a glob or template that cannot name
    lights.
    """
    pattern = _glob_regex(layer_glob)
    _check_template(painting_template)
    first = _first_file(w_path)
    props = read_props(first, max_pixels=max_pixels)
    layers = layers_of(props)
    named: dict[str, str] = {}  # light name -> full layer name
    for layer in layers:
        name = _light_name(pattern, layer)
        if name is None:
            continue
        if name in named:
            raise InputError(
                f"W: layers {named[name]!r} and {layer!r} both give the light {name!r} under {layer_glob!r}; "
                "name the view layer in the glob (e.g. 'ViewLayer.Combined_*')",
                path=first,
            )
        named[name] = layer
    if not named:
        raise InputError(
            f"W: no layer matches {layer_glob!r}; layers: {', '.join(layers) or 'none (one layer only)'}",
            path=first,
        )
    chains = dict(chains or {})
    unknown = sorted(set(chains) - set(named))
    if unknown:
        raise InputError(
            f"W: a W chain for {', '.join(map(repr, unknown))}, but no layer gives that light; "
            f"lights under {layer_glob!r}: {', '.join(named)}",
            path=first,
        )
    lights = [
        Light(name, painting_template.format(light=name), w_path, chains.get(name), weight_layer=layer)
        for name, layer in named.items()
    ]
    missing = [f"{x.name} (layer {x.weight_layer}): {x.painting}" for x in lights if not _exists(x.painting)]
    if missing:
        raise InputError(f"W: light groups without a painting (no such path): {'; '.join(missing)}", path=first)
    return lights


def _glob_regex(glob: str) -> re.Pattern[str]:
    """The glob as a regular expression whose one group is what its ``*`` matched."""
    if glob.count("*") != 1:
        raise UsageError(f"the layer glob {glob!r} needs exactly one '*', the light's name (e.g. 'Combined_*')")
    regex = []
    i = 0
    while i < len(glob):
        char = glob[i]
        end = glob.find("]", i + 2) if char == "[" else -1
        if char == "*":
            regex.append("(.+)")
        elif char == "?":
            regex.append(".")
        elif end > 0:
            body = glob[i + 1 : end]
            regex.append("[" + ("^" + body[1:] if body.startswith("!") else body).replace("\\", "\\\\") + "]")
            i = end
        else:
            regex.append(re.escape(char))
        i += 1
    return re.compile("".join(regex), re.DOTALL)


def _light_name(pattern: re.Pattern[str], layer: str) -> str | None:
    """What the glob's ``*`` matched in the layer's name without its view layer, else in its full name."""
    short = layer.split(".", 1)[1] if "." in layer else layer
    for candidate in (short, layer):
        m = pattern.fullmatch(candidate)
        if m:
            return m.group(1)
    return None


def _check_template(template: str) -> None:
    try:
        one, other = template.format(light="a"), template.format(light="b")
    except (KeyError, IndexError, ValueError) as exc:
        raise UsageError(
            f"the painting template {template!r} is not valid ({exc}); use {{light}} for the name"
        ) from None
    if one == other:
        raise UsageError(f"the painting template {template!r} has no {{light}}: every light would get one painting")


def _first_file(w_path: str) -> str:
    """The file of W's first frame, whose header lists the layers."""
    source = resolve_source("W", w_path)
    if source.is_video:
        raise InputError("W: light groups are layers of an EXR, and a video has none", path=w_path)
    if source.pattern is None:
        assert source.still_path is not None
        return source.still_path
    if not source.frames:
        raise InputError(f"W: no frame of {source.pattern} is on disk", path=w_path)
    return source.path(source.frames[0])


def _exists(path: str) -> bool:
    """A file or directory, or a sequence pattern with a frame on disk."""
    if os.path.exists(path):
        return True
    pattern = parse_pattern(path)
    return pattern is not None and bool(pattern.scan())
