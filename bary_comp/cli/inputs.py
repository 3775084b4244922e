"""The inputs a command line names, as one ``Inputs``: the same for the render and every tool.

Four forms, told apart by the options:

- ``T0 T1 W``: one light, today's composite;
- ``T0 --light [NAME=]T1 W ...``: a base painting and several lights (``--light NAME=T1,W`` too);
- ``T0 W --w-layers GLOB --paintings TEMPLATE``: a light per matching layer of a multilayer W
  (light groups), its painting ``TEMPLATE`` with ``{light}`` replaced (``--light`` may add more);
- ``--ramp P0 P1 ... W``: a tonal ramp.

``--light-filter``, ``--light-layer`` and ``--light-colorspace`` set one light's chain, layers
and colour spaces; ``-w``/``--chain``/``--preset``, ``--t1-layer``/``--w-layer`` and
``--t1-colorspace``/``--w-colorspace`` apply to every light that has no setting of its own. The
pre-flight checks what can only be checked with the inputs (names used twice, knots in order,
chains); this module checks the shape of the command line.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Sequence
from types import SimpleNamespace as Namespace

from bary_comp.cli.options import LIGHT_NAME, ONE_WORD_LIGHT, TWO_WORDS
from bary_comp.errors import UsageError
from bary_comp.pipeline.inputs import Inputs, Light, Ramp, even_knots, light_inputs, ramp_inputs, three_inputs
from bary_comp.pipeline.light_groups import light_group_lights
from bary_comp.pipeline.options import RenderOptions
from bary_comp.settings import RampBasis

FORMS = (
    "give T0 T1 W; or T0 with --light T1 W (repeatable); or T0 W with --w-layers GLOB --paintings TEMPLATE; "
    "or --ramp P0 P1 ... W"
)

_NAMED = re.compile(rf"({LIGHT_NAME})=(.+)")  # NAME=T1, the first word of the two-word form


def _parse_light(text: str, position: int) -> tuple[str, str, str]:
    """(name, painting, weight) of one ``--light`` value; unnamed lights are named by position."""
    if TWO_WORDS in text:
        first, weight = text.split(TWO_WORDS)
        named = _NAMED.fullmatch(first)
        return (named[1], named[2], weight) if named else (str(position), first, weight)
    one = ONE_WORD_LIGHT.fullmatch(text)
    if one is None:
        raise UsageError(f"--light {text}: give --light T1 W, --light NAME=T1 W or --light NAME=T1,W")
    return one[1], one[2], one[3]


def _per_light(values: Sequence[str] | None, option: str, names: Sequence[str]) -> list[tuple[str, str, str]]:
    """(light, role, value) of each ``--light-layer NAME:ROLE=VALUE`` (``option``); role is
    painting or weight."""
    out = []
    for text in values or ():
        target, eq, value = text.partition("=")
        name, colon, role = target.rpartition(":")
        if not (eq and colon and role in ("painting", "weight")):
            raise UsageError(f"{option} {text}: give NAME:painting=VALUE or NAME:weight=VALUE")
        out.append((_known(name, option, names), role, value))
    return out


def _filters(values: Sequence[str] | None, names: Sequence[str]) -> dict[str, str]:
    """Each light's own W chain from ``--light-filter NAME=CHAIN`` (repeatable: applied in order)."""
    chains: dict[str, list[str]] = {}
    for text in values or ():
        name, eq, chain = text.partition("=")
        if not eq:
            raise UsageError(f"--light-filter {text}: give NAME=CHAIN, e.g. key=hue=shift_deg=20")
        chains.setdefault(_known(name, "--light-filter", names), []).append(chain)
    return {name: ",".join(parts) for name, parts in chains.items()}


def _known(name: str, option: str, names: Sequence[str]) -> str:
    if name not in names:
        raise UsageError(f"{option}: no light named {name!r} (the lights: {', '.join(names)})")
    return name


def _with_settings(lights: list[Light], args: Namespace, options: RenderOptions) -> list[Light]:
    """The lights with their own chains, layers and colour spaces, else those of every light."""
    names = [x.name for x in lights]
    chains = _filters(args.light_filter, names)
    own: dict[str, dict[str, str]] = {name: {} for name in names}
    for option, values, what in (
        ("--light-layer", args.light_layer, "layer"),
        ("--light-colorspace", args.light_colorspace, "colorspace"),
    ):
        for name, role, value in _per_light(values, option, names):
            own[name][f"{role}_{what}"] = value
    every = {
        "painting_layer": options.t1_layer,
        "weight_layer": options.w_layer,
        "painting_colorspace": options.t1_colorspace,
        "weight_colorspace": options.w_colorspace,
    }
    out = []
    for light in lights:
        given = {k: v for k, v in every.items() if v is not None and getattr(light, k) is None}
        chain = chains.get(light.name, options.chain if light.chain is None else light.chain)
        out.append(dataclasses.replace(light, chain=chain, **{**given, **own[light.name]}))
    return out


def _knots(text: str | None, count: int) -> tuple[float, ...]:
    """``--knots 0,0.4,1`` (default: ``count`` knots evenly spaced from 0 to 1)."""
    if text is None:
        return even_knots(count)
    try:
        return tuple(float(part) for part in text.split(","))
    except ValueError:
        raise UsageError(f"--knots: give numbers separated by commas, e.g. 0,0.4,1; got {text!r}") from None


def _refuse(form: str, **given: object) -> None:
    """A usage error for the first option of ``given`` that is set, as it means nothing in ``form``."""
    for name, value in given.items():
        if value:
            raise UsageError(f"--{name.replace('_', '-')} does not apply to {form}")


def inputs_from_args(args: Namespace, options: RenderOptions) -> Inputs:
    """The ``Inputs`` of a command line: ``args.inputs`` (the paths) and the input-form options."""
    paths = list(args.inputs)
    per_light = dict(
        light_filter=args.light_filter, light_layer=args.light_layer, light_colorspace=args.light_colorspace
    )
    if args.ramp:
        _refuse("a ramp", light=args.light, w_layers=args.w_layers, paintings=args.paintings, **per_light)
        _refuse(
            "a ramp (its paintings are read as they are)",
            t0_layer=options.t0_layer,
            t1_layer=options.t1_layer,
            t0_colorspace=options.t0_colorspace,
            t1_colorspace=options.t1_colorspace,
        )
        if len(paths) < 3:
            raise UsageError(f"--ramp takes two or more paintings and W, got {len(paths)} input(s): {FORMS}")
        ramp = Ramp(_knots(args.knots, len(paths) - 1), args.basis)
        return ramp_inputs(paths[:-1], paths[-1], ramp, options)
    _refuse("inputs without --ramp", knots=args.knots, basis=args.basis != RampBasis.linear)
    if args.paintings is not None and args.w_layers is None:
        raise UsageError("--paintings names the lit paintings of --w-layers: give both")
    if not args.light and args.w_layers is None:
        _refuse("T0 T1 W (it names no lights)", **per_light)
        if len(paths) != 3:
            raise UsageError(f"{len(paths)} input(s) given: {FORMS}")
        t0, t1, w = paths
        return three_inputs(t0, t1, w, options)
    lights: list[Light] = []
    if args.w_layers is not None:
        if len(paths) != 2:
            raise UsageError(f"--w-layers takes T0 and the multilayer W, got {len(paths)} input(s): {FORMS}")
        if args.paintings is None:
            raise UsageError("--w-layers: give --paintings TEMPLATE, e.g. 'T1_{light}/', for each light's painting")
        if options.w_layer is not None:
            raise UsageError("--w-layer and --w-layers: --w-layers picks W's layers")
        lights += light_group_lights(paths[1], args.w_layers, args.paintings, max_pixels=options.max_pixels)
    elif len(paths) != 1:
        raise UsageError(f"--light takes T0 alone before it, got {len(paths)} input(s): {FORMS}")
    for position, text in enumerate(args.light or (), start=1):
        name, painting, weight = _parse_light(text, position)
        lights.append(Light(name, painting, weight))
    return light_inputs(paths[0], _with_settings(lights, args, options), options)
