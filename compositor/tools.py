"""``bary-comp`` tools beside the render: the filter listing (and look-development commands)."""

from __future__ import annotations

import json
from typing import Annotated

import typer

from .cli import APP_SETTINGS

tools_app = typer.Typer(no_args_is_help=True, **APP_SETTINGS)


@tools_app.command("filters")
def filters_command(
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable listing.")] = False,
) -> None:
    """List every W filter and preset with parameters, units, defaults, ranges and colour space."""
    import filters

    if as_json:
        typer.echo(json.dumps(filters.describe(), indent=2))
    else:
        typer.echo(filters.format_listing())
