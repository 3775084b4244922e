"""The render command line and the recipe of what the tuner shows: its inputs through a look.

One function, :func:`render_command`, prints the command for every input form (T0 T1 W, several
lights, a ramp); the settings are printed by the function it is given, the CLI's own printing of
render arguments where ``bary-comp tune`` starts the tuner (``bary_comp.cli.tools``: passed in,
as the CLI imports the tuner), so the tuner and the CLI cannot disagree about an option's name. :func:`look_inputs` gives the inputs with the look's chains and knots in place,
which is what Save writes as a recipe.
"""

from __future__ import annotations

import dataclasses
import shlex
from collections.abc import Callable, Sequence

from bary_comp.lookdev.tune.look import Look
from bary_comp.pipeline.inputs import Inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe import Recipe

#: The output the printed command and the saved recipe name (the artist edits it).
OUTPUT = "out.mp4"

#: Prints the render command's options of a RenderOptions' settings (non-defaults only).
SettingsArgs = Callable[[RenderOptions], Sequence[str]]


def look_inputs(inputs: Inputs, look: Look) -> Inputs:
    """``inputs`` with each weight's chain the look's (and a ramp's knots the look's)."""
    weights = tuple(
        dataclasses.replace(spec, chain=chain or None) for spec, chain in zip(inputs.weights, look.chains, strict=True)
    )
    ramp = inputs.ramp
    if ramp is not None and look.knots is not None:
        ramp = dataclasses.replace(ramp, knots=look.knots)
    return dataclasses.replace(inputs, weights=weights, ramp=ramp)


def look_recipe(inputs: Inputs, options: RenderOptions, look: Look) -> Recipe:
    """The recipe that renders ``inputs`` through ``look`` with ``options``' settings."""
    return Recipe(look_inputs(inputs, look), dataclasses.replace(options, chain=None), OUTPUT)


def render_command(
    inputs: Inputs, options: RenderOptions, look: Look, settings_args: SettingsArgs, chain_file: str | None = None
) -> str:
    """The ``bary-comp`` command line that renders ``inputs`` through ``look``, ``options``'
    settings printed by ``settings_args``. With ``chain_file``, the first weight's chain is read
    from that file (``--chain``) instead of written out (T0 T1 W and ramps: the file Save wrote)."""
    inputs = look_inputs(inputs, look)
    # The per-input settings are written per input below; the rest as the CLI prints them.
    settings = dataclasses.replace(
        options,
        chain=None,
        t0_layer=None,
        t1_layer=None,
        w_layer=None,
        t0_colorspace=None,
        t1_colorspace=None,
        w_colorspace=None,
    )
    base, weights = inputs.base, inputs.weights
    words = ["bary-comp"]
    if inputs.ramp is not None:
        (w,) = weights
        knots = ",".join(repr(float(k)) for k in inputs.ramp.knots)
        words += ["--ramp", *(s.path for s in (base, *inputs.paintings)), w.path, "--knots", knots]
        words += ["--basis", str(inputs.ramp.basis)]
        words += _flags(("--w-layer", w.layer), ("--w-colorspace", w.colorspace))
        words += _chain_words(w.chain, chain_file)
    elif inputs.is_three:
        ((t1,), (w,)) = inputs.paintings, weights
        words += [base.path, t1.path, w.path]
        words += _flags(
            ("--t0-layer", base.layer),
            ("--t1-layer", t1.layer),
            ("--w-layer", w.layer),
            ("--t0-colorspace", base.colorspace),
            ("--t1-colorspace", t1.colorspace),
            ("--w-colorspace", w.colorspace),
        )
        words += _chain_words(w.chain, chain_file)
    else:
        words += [base.path, *_flags(("--t0-layer", base.layer), ("--t0-colorspace", base.colorspace))]
        for painting, weight in zip(inputs.paintings, weights, strict=True):
            name = weight.light
            words += ["--light", f"{name}={painting.path},{weight.path}"]
            if weight.chain:
                words += ["--light-filter", f"{name}={weight.chain}"]
            for option, what in (("--light-layer", "layer"), ("--light-colorspace", "colorspace")):
                for role, spec in (("painting", painting), ("weight", weight)):
                    if (value := getattr(spec, what)) is not None:
                        words += [option, f"{name}:{role}={value}"]
    words += ["-o", OUTPUT, *settings_args(settings)]
    return shlex.join(words)


def _flags(*pairs: tuple[str, str | None]) -> list[str]:
    return [word for flag, value in pairs if value is not None for word in (flag, value)]


def _chain_words(chain, chain_file: str | None) -> list[str]:
    if chain_file is not None:
        return ["--chain", chain_file]
    return ["-w", str(chain)] if chain else []


__all__ = ["OUTPUT", "SettingsArgs", "look_inputs", "look_recipe", "render_command"]
