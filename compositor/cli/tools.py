"""``bary-comp`` tools beside the render: inspect, preview, tune and the filter listing.

The input options (frames, missing, layers, colour spaces, blend space) and the chain options
(``-w``, ``--chain``, ``--preset``) have the render command's names, so a command line moves
between ``bary-comp`` and its tools by changing the first word.
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path
from typing import Annotated

import typer

from compositor.cli.options import (
    APP_SETTINGS,
    BlendOpt,
    ChainOpt,
    ClampOpt,
    MaxPixelsOpt,
    MissingOpt,
    OcioOpt,
    PresetOpt,
    T0Arg,
    T0Layer,
    T0Space,
    T1Arg,
    T1Layer,
    T1Space,
    VideoFpsOpt,
    VideoStartOpt,
    WArg,
    WFilterOpt,
    WLayer,
    WorkingOpt,
    WSpace,
    build_chain,
    fail,
)
from compositor.settings import DEFAULT_MAX_PIXELS, BlendSpace, Missing

tools_app = typer.Typer(no_args_is_help=True, **APP_SETTINGS)


def _options(**kw):
    """RenderOptions from the shared input options (enums to their values, paths to str)."""
    from compositor.pipeline.options import RenderOptions

    kw["missing"] = kw["missing"].value
    kw["blend_space"] = kw["blend_space"].value
    kw["ocio"] = str(kw["ocio"]) if kw.get("ocio") else None
    return RenderOptions(**kw)


def _render_args(options) -> list[str]:
    """The render command's options that reproduce these input settings (non-defaults only)."""
    from compositor.pipeline.options import RenderOptions

    default = RenderOptions()
    args: list[str] = []
    for name in (
        "missing",
        "t0_layer",
        "t1_layer",
        "w_layer",
        "t0_colorspace",
        "t1_colorspace",
        "w_colorspace",
        "ocio",
        "blend_space",
        "working_space",
        "video_start",
        "video_fps",
        "fps",
    ):
        value = getattr(options, name)
        if value is not None and value != getattr(default, name):
            args += [f"--{name.replace('_', '-')}", str(value)]
    if not options.clamp_w:
        args.append("--no-clamp-w")
    return args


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


@tools_app.command("inspect", epilog="Exit status: 0 when a render would start, 2 when the pre-flight finds problems.")
def inspect_command(
    t0: T0Arg,
    t1: T1Arg,
    w: WArg,
    frames: Annotated[
        str | None, typer.Option(help="Frames a render would do, a frame set: 1001-1048, 1,5,9. Default: all.")
    ] = None,
    missing: MissingOpt = Missing.error,
    video_start: VideoStartOpt = None,
    video_fps: VideoFpsOpt = None,
    t0_layer: T0Layer = None,
    t1_layer: T1Layer = None,
    w_layer: WLayer = None,
    t0_colorspace: T0Space = None,
    t1_colorspace: T1Space = None,
    w_colorspace: WSpace = None,
    ocio: OcioOpt = None,
    blend_space: BlendOpt = BlendSpace.linear,
    working_space: WorkingOpt = None,
    display: Annotated[
        str | None, typer.Option(help="OCIO display for display-referred outputs (with --view).")
    ] = None,
    view: Annotated[str | None, typer.Option(help="OCIO view for display-referred outputs (with --display).")] = None,
    w_filter: WFilterOpt = None,
    chain: ChainOpt = None,
    preset: PresetOpt = None,
    output: Annotated[
        str | None,
        typer.Option("-o", "--output", help="Also check this output as a render would (exists? inside an input?)."),
    ] = None,
    max_pixels: MaxPixelsOpt = DEFAULT_MAX_PIXELS,
    as_json: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
) -> None:
    """Show what the inputs are (sequence, frames, gaps, size, windows, channels, layers, pixel
    type, colour space and why, fps) and what a render would do, with every problem found.
    (bary-comp inspect OUTPUT prints the recipe an output was rendered with.)"""
    from compositor.errors import BaryCompError
    from compositor.lookdev.inspect import format_report, inspect_inputs

    w_chain = build_chain(w_filter or [], chain, preset or [])
    opts = _options(
        frames=frames,
        missing=missing,
        t0_layer=t0_layer,
        t1_layer=t1_layer,
        w_layer=w_layer,
        t0_colorspace=t0_colorspace,
        t1_colorspace=t1_colorspace,
        w_colorspace=w_colorspace,
        ocio=ocio,
        blend_space=blend_space,
        working_space=working_space,
        display=display,
        view=view,
        chain=w_chain,
        max_pixels=max_pixels,
        video_start=video_start,
        video_fps=video_fps,
    )
    try:
        report = inspect_inputs(t0, t1, w, opts, output)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    if as_json:
        typer.echo(json.dumps(report.to_dict(), indent=2))
    else:
        typer.echo(format_report(report), nl=False)
    raise typer.Exit(report.exit_code)


@tools_app.command("preview")
def preview_command(
    t0: T0Arg,
    t1: T1Arg,
    w: WArg,
    output: Annotated[
        str, typer.Option("-o", "--output", help="The contact sheet to write (.png).", show_default=False)
    ],
    frame: Annotated[
        list[int], typer.Option("--frame", help="Frame to show (repeatable: one row per frame).", show_default=False)
    ],
    compare: Annotated[
        str | None, typer.Option(help="A second W chain (filtergraph) shown beside the first, for a before/after.")
    ] = None,
    missing: MissingOpt = Missing.error,
    video_start: VideoStartOpt = None,
    video_fps: VideoFpsOpt = None,
    t0_layer: T0Layer = None,
    t1_layer: T1Layer = None,
    w_layer: WLayer = None,
    t0_colorspace: T0Space = None,
    t1_colorspace: T1Space = None,
    w_colorspace: WSpace = None,
    ocio: OcioOpt = None,
    blend_space: BlendOpt = BlendSpace.linear,
    working_space: WorkingOpt = None,
    clamp_w: ClampOpt = True,
    w_filter: WFilterOpt = None,
    chain: ChainOpt = None,
    preset: PresetOpt = None,
    tile_width: Annotated[int, typer.Option(min=0, help="Widest tile in pixels (0: full resolution).")] = 640,
    overwrite: Annotated[bool, typer.Option(help="Replace an existing sheet.")] = False,
    max_pixels: MaxPixelsOpt = DEFAULT_MAX_PIXELS,
) -> None:
    """Write a PNG contact sheet of FRAME: T0, T1, W, W after the chain and the composite, labelled,
    in display colour (decodes only that frame and the neighbours temporal filters need)."""
    import filters
    from compositor.errors import BaryCompError
    from compositor.lookdev.preview import make_preview

    w_chain = build_chain(w_filter or [], chain, preset or [])
    second = None
    if compare is not None:
        try:
            second = filters.parse(compare)
        except filters.FilterError as exc:
            fail(f"--compare: {exc}", 2)
    opts = _options(
        missing=missing,
        t0_layer=t0_layer,
        t1_layer=t1_layer,
        w_layer=w_layer,
        t0_colorspace=t0_colorspace,
        t1_colorspace=t1_colorspace,
        w_colorspace=w_colorspace,
        ocio=ocio,
        blend_space=blend_space,
        working_space=working_space,
        clamp_w=clamp_w,
        chain=w_chain,
        max_pixels=max_pixels,
        video_start=video_start,
        video_fps=video_fps,
    )
    try:
        summary = make_preview(
            t0, t1, w, output, frame, opts, compare=second, tile_width=tile_width or None, overwrite=overwrite
        )
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    typer.echo(
        f"bary-comp: wrote {summary['output']} ({summary['width']}x{summary['height']}, "
        f"frame(s) {', '.join(map(str, summary['frames']))})",
        err=True,
    )


@tools_app.command("tune")
def tune_command(
    t0: T0Arg,
    t1: T1Arg,
    w: WArg,
    missing: MissingOpt = Missing.error,
    video_start: VideoStartOpt = None,
    video_fps: VideoFpsOpt = None,
    t0_layer: T0Layer = None,
    t1_layer: T1Layer = None,
    w_layer: WLayer = None,
    t0_colorspace: T0Space = None,
    t1_colorspace: T1Space = None,
    w_colorspace: WSpace = None,
    ocio: OcioOpt = None,
    blend_space: BlendOpt = BlendSpace.linear,
    working_space: WorkingOpt = None,
    clamp_w: ClampOpt = True,
    w_filter: WFilterOpt = None,
    chain: Annotated[
        Path | None, typer.Option(help="W chain file to start from and to save to (created on Save if missing).")
    ] = None,
    preset: PresetOpt = None,
    save: Annotated[
        Path | None, typer.Option(help="Where Save writes the chain (default: the --chain file, else ./look.toml).")
    ] = None,
    port: Annotated[int, typer.Option(min=0, max=65535, help="Port to listen on (0: a free one).")] = 0,
    host: Annotated[
        str, typer.Option(help="Address to listen on; keep the loopback default unless you trust the network.")
    ] = "127.0.0.1",
    preview_width: Annotated[
        int, typer.Option(min=16, help="Width the page's images start at (the page offers 480, 960 and full as well).")
    ] = 960,
    fps: Annotated[float | None, typer.Option(help="Playback frame rate (default: input metadata, else 24).")] = None,
    no_browser: Annotated[bool, typer.Option("--no-browser", help="Do not open a web browser.")] = False,
    max_pixels: MaxPixelsOpt = DEFAULT_MAX_PIXELS,
) -> None:
    """Tune the W chain live in a web page: sliders per filter parameter, frame scrubber, W / W after
    the chain / composite views, Save to a chain file. Prints the page's URL; Ctrl-C stops."""
    from compositor.errors import BaryCompError
    from compositor.lookdev.tune import TuneSession, serve

    start_file = chain if chain is not None and chain.exists() else None
    w_chain = build_chain(w_filter or [], start_file, preset or [])
    opts = _options(
        missing=missing,
        t0_layer=t0_layer,
        t1_layer=t1_layer,
        w_layer=w_layer,
        t0_colorspace=t0_colorspace,
        t1_colorspace=t1_colorspace,
        w_colorspace=w_colorspace,
        ocio=ocio,
        blend_space=blend_space,
        working_space=working_space,
        clamp_w=clamp_w,
        chain=w_chain,
        max_pixels=max_pixels,
        video_start=video_start,
        video_fps=video_fps,
        fps=fps,
    )
    save_path = save or chain or Path("look.toml")
    command = ["bary-comp", t0, t1, w, "-o", "out.mp4", *_render_args(opts)]
    try:
        session = TuneSession(
            t0, t1, w, opts, save_path=save_path, preview_width=preview_width, command_prefix=shlex.join(command)
        )
        code = serve(session, host=host, port=port, open_browser=not no_browser)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    raise typer.Exit(code)
