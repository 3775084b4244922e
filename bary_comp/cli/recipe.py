"""``bary-comp render RECIPE`` and ``bary-comp inspect OUTPUT``: recipes on the command line.

``render`` hands the recipe to the render command as the defaults of its options (click's
``default_map``), so a recipe renders exactly as the same command line does, and any render
option given after the recipe overrides the recipe's. The render command itself comes in as
``ctx.obj`` (the caller, ``bary_comp.cli.app``, owns it).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from bary_comp.cli.options import APP_SETTINGS, fail

RENDER_EPILOG = """\
A recipe is a TOML file (data only: nothing in it is run or expanded). Paths in it are relative
to its folder. Every key but the inputs is optional; a setting has the name of its render
option (--blend-space is blend_space). For example:

\b
    version = 1
    [inputs]
    T0 = "T0"                 # or several lights: T0 and [[inputs.light]] tables
    T1 = "T1"                 #   (name, painting, weight, chain, ..._layer, ..._colorspace)
    W = "W"                   #   and/or [inputs.light_group] (weight, layers, paintings, chains);
                              # or a ramp: paintings = [...], W, knots, basis
    w_layer = "diffuse"
    chain = "hue=shift_deg=30,blur=sigma_px=2"
    [render]
    frames = "1001-1048"
    missing = "hold"
    [output]
    path = "comp/c.####.exr"
    exr_type = "float"

Any option of the render command (bary-comp --help) may follow RECIPE and overrides the
recipe's: bary-comp render shot.toml --frames 1001-1010 -o test/c.####.png. A -w, --chain or
--preset given there replaces the recipe's chain. --save-recipe FILE writes the recipe of the
command line (recipe and overrides) once the pre-flight passes, then renders.

Every output records its recipe (EXR header, PNG text, TIFF/JPEG description, DPX user data,
video tags): bary-comp inspect OUTPUT prints it, --save-recipe FILE there writes it.
"""

recipe_app = typer.Typer(**APP_SETTINGS)

_CHAIN_OPTIONS = ("--w-filter", "--chain", "--preset")
_INSPECT_FLAGS = ("--json", "-h", "--help")


@recipe_app.command(
    "render",
    context_settings={"allow_extra_args": True, "ignore_unknown_options": True},
    epilog=RENDER_EPILOG,
)
def render_recipe_command(
    ctx: typer.Context,
    recipe: Annotated[
        Path, typer.Argument(metavar="RECIPE", help="The recipe (.toml), first; render options may follow it.")
    ],
) -> None:
    """Render the shot a recipe names: its inputs, W chains, settings and output."""
    from bary_comp.errors import BaryCompError
    from bary_comp.recipe import load_recipe

    try:
        defaults = render_defaults(load_recipe(recipe), ctx.args, source=str(recipe))
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    ctx.obj(list(ctx.args), prog_name=f"bary-comp render {recipe}", default_map=defaults)


def render_defaults(recipe, args: list[str], *, source: str) -> dict[str, object]:
    """The render command's option values that give ``recipe`` (click's ``default_map``): the
    paths and input-form options of its inputs, and every setting off its default; errors name
    the recipe file ``source``."""
    from dataclasses import fields

    from bary_comp.pipeline.options import RenderOptions
    from bary_comp.recipe.model import normal_chain

    values = _input_values(recipe.inputs, source)
    if recipe.output is not None:
        values["output"] = recipe.output
    opts, default = recipe.options, RenderOptions()
    for f in fields(RenderOptions):
        value = getattr(opts, f.name)
        if f.name != "chain" and value != getattr(default, f.name):
            values[f.name] = ",".join(map(str, value)) if isinstance(value, (tuple, list)) else value
    given = any(a.startswith(_CHAIN_OPTIONS) or (a.startswith("-w") and not a.startswith("--")) for a in args)
    if (chain := normal_chain(opts.chain)) is not None and not given:
        values["w_filter"] = [str(chain)]
    return values


def _input_values(inputs, source: str) -> dict[str, object]:
    """The paths and the input-form options (--light, --light-filter, ..., --ramp) of ``inputs``."""
    import re

    from bary_comp.cli.options import LIGHT_NAME, TWO_WORDS
    from bary_comp.errors import UsageError
    from bary_comp.recipe.model import normal_chain

    if inputs.ramp is not None:
        paths = [s.path for s in (inputs.base, *inputs.paintings, *inputs.weights)]
        knots = ",".join(repr(float(k)) for k in inputs.ramp.knots)
        return {"inputs": paths, "ramp": True, "knots": knots, "basis": inputs.ramp.basis}
    if all(s.light is None for s in inputs.weights):
        return {"inputs": [s.path for s in inputs]}
    values: dict[str, list[str]] = {"light": [], "light_filter": [], "light_layer": [], "light_colorspace": []}
    for painting, weight in zip(inputs.paintings, inputs.weights, strict=True):
        name = weight.light
        if not re.fullmatch(LIGHT_NAME, name):
            raise UsageError(
                f"the light {name!r}: a light rendered from the command line is named with letters, digits, _ . -",
                path=source,
            )
        values["light"].append(f"{name}={painting.path}{TWO_WORDS}{weight.path}")
        if (chain := normal_chain(weight.chain)) is not None:
            values["light_filter"].append(f"{name}={chain}")
        for spec, role in ((painting, "painting"), (weight, "weight")):
            if spec.layer is not None:
                values["light_layer"].append(f"{name}:{role}={spec.layer}")
            if spec.colorspace is not None:
                values["light_colorspace"].append(f"{name}:{role}={spec.colorspace}")
    return {"inputs": [inputs.base.path], **{k: v for k, v in values.items() if v}}


def is_output_inspect(args: list[str]) -> bool:
    """``inspect OUTPUT [--json] [--save-recipe FILE]``: one argument, an output (the
    three-argument ``inspect T0 T1 W`` takes the rest)."""
    if args[:1] != ["inspect"]:
        return False
    rest, positional = iter(args[1:]), []
    for arg in rest:
        if arg == "--save-recipe":
            next(rest, None)
        elif arg.startswith("-") and arg not in _INSPECT_FLAGS and not arg.startswith("--save-recipe="):
            return False
        elif not arg.startswith("-"):
            positional.append(arg)
    return len(positional) == 1


@recipe_app.command("inspect")
def inspect_output_command(
    output: Annotated[
        str,
        typer.Argument(
            help="An output: a file, a sequence pattern or folder, or a video; or a recipe (.toml).",
            show_default=False,
        ),
    ],
    as_json: Annotated[bool, typer.Option("--json", help="Print the recipe as JSON.")] = False,
    save_recipe: Annotated[Path | None, typer.Option(help="Write the recipe to this file.")] = None,
) -> None:
    """Print the recipe an output recorded: bary-comp render FILE renders that output again.
    Given a recipe, describe its inputs and what a render of it would do, as bary-comp inspect
    T0 T1 W does (exit status 2 when the pre-flight finds problems)."""
    import tomllib

    from bary_comp.errors import BaryCompError
    from bary_comp.recipe import recipe_toml
    from bary_comp.recipe import save_recipe as write
    from bary_comp.recipe.embedded import recorded_recipe_of

    if output.lower().endswith(".toml"):
        _inspect_recipe(output, as_json, save_recipe)
    try:
        recipe = recorded_recipe_of(output)
        if save_recipe is not None:
            write(recipe, save_recipe)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    text = recipe_toml(recipe)
    if as_json:
        typer.echo(json.dumps({"output": recipe.output, "recipe": tomllib.loads(text), "toml": text}, indent=2))
    else:
        typer.echo(text, nl=False)
    if save_recipe is not None:
        typer.echo(f"bary-comp: wrote {save_recipe}", err=True)


def _inspect_recipe(path: str, as_json: bool, save: Path | None) -> None:
    """The inspect report of a recipe's inputs, settings and output; exits with its status.
    ``save`` gets the recipe as read (a light group as its lights)."""
    from bary_comp.errors import BaryCompError
    from bary_comp.lookdev.inspect import format_report, inspect_for
    from bary_comp.recipe import load_recipe, save_recipe

    try:
        recipe = load_recipe(path)
        if save is not None:
            save_recipe(recipe, save)
        report = inspect_for(recipe.inputs, recipe.options, recipe.output)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    if as_json:
        typer.echo(json.dumps(report.to_dict(), indent=2))
    else:
        typer.echo(format_report(report), nl=False)
    raise typer.Exit(report.exit_code)


def save_command_recipe(path: Path, inputs, options, output: str) -> None:
    """``--save-recipe`` of the render command: the recipe of its command line."""
    from bary_comp.errors import BaryCompError
    from bary_comp.recipe import Recipe, save_recipe

    try:
        save_recipe(Recipe(inputs, options, output), path)
    except BaryCompError as exc:
        fail(f"--save-recipe: {exc}", exc.exit_code)
