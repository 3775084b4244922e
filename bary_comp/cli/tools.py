"""``bary-comp`` tools beside the render: inspect, preview, tune and the filter listing.

The input options (frames, missing, layers, colour spaces, blend space) and the chain options
(``-w``, ``--chain``, ``--preset``) have the render command's names, so a command line moves
between ``bary-comp`` and its tools by changing the first word.
"""

from __future__ import annotations

from pathlib import Path

import typer

from bary_comp.cli.options import (
    APP_SETTINGS,
    CHAIN_FILE,
    CLAMP_W,
    DISPLAY_VIEW,
    FPS,
    INPUT_FORMS,
    INPUTS,
    INPUTS_ARG,
    MAX_PIXELS,
    PRESET,
    REQUIRED,
    W_FILTER,
    InputsCommand,
    Namespace,
    build_chain,
    command,
    fail,
    opt,
    render_args,
    render_options,
    setting,
)

tools_app = typer.Typer(no_args_is_help=True, **APP_SETTINGS)

# The settings a tool passes on to the render command it prints (tune's "copy command").
_RENDER_SETTINGS = (*INPUTS, CLAMP_W, FPS)


def _render_args(options) -> list[str]:
    """The render command's options that reproduce these input settings (non-defaults only)."""
    return render_args(_RENDER_SETTINGS, options)


@tools_app.command("filters")
@command([opt("as_json", bool, False, "Machine-readable listing.", "--json")])
def filters_command(args: Namespace) -> None:
    """List every W filter and preset with parameters, units, defaults, ranges and colour space."""
    import json

    from bary_comp import filters

    if args.as_json:
        typer.echo(json.dumps(filters.describe(), indent=2))
    else:
        typer.echo(filters.format_listing())


INSPECT = (
    INPUTS_ARG,
    setting("frames", str | None, None, "Frames a render would do, a frame set: 1001-1048, 1,5,9. Default: all."),
    *INPUTS,
    *INPUT_FORMS,
    *DISPLAY_VIEW,
    W_FILTER,
    CHAIN_FILE,
    PRESET,
    opt(
        "output",
        str | None,
        None,
        "Also check this output as a render would (exists? inside an input?).",
        "-o",
        "--output",
    ),
    MAX_PIXELS,
    opt("as_json", bool, False, "Print the report as JSON.", "--json"),
)


@tools_app.command(
    "inspect",
    cls=InputsCommand,
    epilog="Exit status: 0 when a render would start, 2 when the pre-flight finds problems.",
)
@command(INSPECT)
def inspect_command(args: Namespace) -> None:
    """Show what the inputs are (sequence, frames, gaps, size, windows, channels, layers, pixel
    type, colour space and why, fps) and what a render would do, with every problem found.
    (bary-comp inspect OUTPUT prints the recipe an output was rendered with.)"""
    import json

    from bary_comp.cli.inputs import inputs_from_args
    from bary_comp.errors import BaryCompError
    from bary_comp.lookdev.inspect import format_report, inspect_for

    w_chain = build_chain(args.w_filter, args.chain, args.preset)
    opts = render_options(INSPECT, args, chain=w_chain)
    try:
        report = inspect_for(inputs_from_args(args, opts), opts, args.output)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    if args.as_json:
        typer.echo(json.dumps(report.to_dict(), indent=2))
    else:
        typer.echo(format_report(report), nl=False)
    raise typer.Exit(report.exit_code)


PREVIEW = (
    INPUTS_ARG,
    opt("output", str, REQUIRED, "The contact sheet to write (.png).", "-o", "--output", show_default=False),
    opt("frame", list[int], REQUIRED, "Frame to show (repeatable: one row per frame).", "--frame", show_default=False),
    opt("compare", str | None, None, "A second W chain (filtergraph) shown beside the first, for a before/after."),
    *INPUTS,
    *INPUT_FORMS,
    CLAMP_W,
    W_FILTER,
    CHAIN_FILE,
    PRESET,
    opt("tile_width", int, 640, "Widest tile in pixels (0: full resolution).", min=0),
    opt("overwrite", bool, False, "Replace an existing sheet."),
    MAX_PIXELS,
)


@tools_app.command("preview", cls=InputsCommand)
@command(PREVIEW)
def preview_command(args: Namespace) -> None:
    """Write a PNG contact sheet of FRAME: T0, T1, W, W after the chain and the composite (several
    lights or a ramp: every painting and weight), labelled, in display colour (decodes only that
    frame and the neighbours temporal filters need)."""
    from bary_comp import filters
    from bary_comp.cli.inputs import inputs_from_args
    from bary_comp.errors import BaryCompError
    from bary_comp.lookdev.preview import make_preview_for

    w_chain = build_chain(args.w_filter, args.chain, args.preset)
    second = None
    if args.compare is not None:
        try:
            second = filters.parse(args.compare)
        except filters.FilterError as exc:
            fail(f"--compare: {exc}", 2)
    opts = render_options(PREVIEW, args, chain=w_chain)
    try:
        summary = make_preview_for(
            inputs_from_args(args, opts),
            args.output,
            args.frame,
            opts,
            compare=second,
            tile_width=args.tile_width or None,
            overwrite=args.overwrite,
        )
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    typer.echo(
        f"bary-comp: wrote {summary['output']} ({summary['width']}x{summary['height']}, "
        f"frame(s) {', '.join(map(str, summary['frames']))})",
        err=True,
    )


TUNE = (
    INPUTS_ARG,
    *INPUTS,
    *INPUT_FORMS,
    CLAMP_W,
    W_FILTER,
    opt("chain", Path | None, None, "W chain file to start from and to save to (created on Save if missing)."),
    PRESET,
    opt("save", Path | None, None, "Where Save writes the chain (default: the --chain file, else ./look.toml)."),
    opt(
        "save_recipe",
        Path | None,
        None,
        "Where Save recipe writes the whole look, every input and chain (default: beside the chain file, NAME.recipe.toml).",
    ),
    opt("port", int, 0, "Port to listen on (0: a free one).", min=0, max=65535),
    opt("host", str, "127.0.0.1", "Address to listen on; keep the loopback default unless you trust the network."),
    opt(
        "preview_width",
        int,
        960,
        "Width the page's images start at (the page offers 480, 960 and full as well).",
        min=16,
    ),
    setting("fps", float | None, None, "Playback frame rate (default: input metadata, else 24)."),
    opt("no_browser", bool, False, "Do not open a web browser.", "--no-browser"),
    MAX_PIXELS,
)


@tools_app.command("tune", cls=InputsCommand)
@command(TUNE)
def tune_command(args: Namespace) -> None:
    """Tune the W chain live in a web page: sliders per filter parameter, frame scrubber, W / W after
    the chain / composite views, Save to a chain file. Prints the page's URL; Ctrl-C stops."""
    from bary_comp.cli.inputs import inputs_from_args
    from bary_comp.errors import BaryCompError
    from bary_comp.lookdev.tune import TuneSession, serve

    chain = args.chain
    start_file = chain if chain is not None and chain.exists() else None
    w_chain = build_chain(args.w_filter, start_file, args.preset)
    opts = render_options(TUNE, args, chain=w_chain)
    save_path = args.save or chain or Path("look.toml")
    try:
        session = TuneSession.for_inputs(
            inputs_from_args(args, opts),
            opts,
            save_path=save_path,
            recipe_path=args.save_recipe,
            preview_width=args.preview_width,
            settings_args=_render_args,
        )
        code = serve(session, host=args.host, port=args.port, open_browser=not args.no_browser)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    raise typer.Exit(code)
