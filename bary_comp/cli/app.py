"""The ``bary-comp`` command line.

``bary-comp T0 T1 W -o OUT`` renders (several lights and ramps too: ``cli/inputs.py``);
``bary-comp inspect|preview|tune|filters ...`` are the tools beside it. Modules --help does not
need (numpy, OpenImageIO, even json) are imported inside the commands, so it starts fast.
"""

from __future__ import annotations

import os
import sys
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
    render_options,
    setting,
)
from bary_comp.cli.proxy import EPILOG as PROXY_EPILOG
from bary_comp.cli.proxy import proxy_command
from bary_comp.cli.recipe import is_output_inspect, recipe_app, save_command_recipe
from bary_comp.cli.running import composite
from bary_comp.cli.tools import tools_app
from bary_comp.settings import CodecName, ExrCompression, ExrType
from bary_comp.version import __version__

EXAMPLES = """\
Examples:

\b
  bary-comp T0/ T1/ W/ -o out.mp4
  bary-comp shot/t0.####.exr shot/t1.####.exr shot/w.####.exr -o comp/c.####.exr --frames 1001-1048
  bary-comp painting.png T1/ W/ -o out.mov --codec prores4444
  bary-comp T0/ T1/ W/ -o out.mp4 -w "hue=shift_deg=30,saturation=factor=1.6,blur=sigma_px=3"
  bary-comp T0/ T1/ W/ -o out/c.####.png --preset pointillist --blend-space display

Several lights (C = T0 + sum of W_i*(T1_i - T0)), light groups of a multilayer W, a tonal ramp:

\b
  bary-comp T0/ --light T1_key/ W_key/ --light T1_rim/ W_rim/ -o out.mp4
  bary-comp T0/ --light key=T1_key/,W_key/ --light rim=T1_rim/,W_rim/ --light-filter rim="blur=sigma_px=4" -o out.mp4
  bary-comp T0/ render.####.exr --w-layers 'Combined_*' --paintings 'T1_{light}/' -o out.mp4
  bary-comp --ramp shadow/ halftone/ lit/ W/ --knots 0,0.4,1 -o out.mp4

\b
Other commands: bary-comp inspect INPUTS | preview | tune | filters | proxy MASKS  (each has --help)
The scene stage: bary-comp scene SCENE --t0-painting F --t1-painting F --passes DIR | blender-addon
Recipes: bary-comp render shot.toml | inspect OUTPUT  (see bary-comp render --help)
"""


def _version(value: bool) -> None:
    if value:
        typer.echo(f"bary-comp {__version__}")
        raise typer.Exit()


def _list_filters(value: bool) -> None:
    if value:
        from bary_comp import filters

        typer.echo(filters.format_listing())
        raise typer.Exit()


RENDER = (
    INPUTS_ARG,
    opt(
        "output",
        str,
        REQUIRED,
        "Output: a pattern (out/c.####.exr, .png, .tif, .jpg, .dpx) or a video (.mp4, .mov, .webm, .mkv).",
        "-o",
        "--output",
        show_default=False,
    ),
    setting("frames", str | None, None, "Frames to render, a frame set: 1001-1048, 1-100x2, 1,5,9. Default: all."),
    *INPUTS,
    *INPUT_FORMS,
    CLAMP_W,
    *DISPLAY_VIEW,
    W_FILTER,
    CHAIN_FILE,
    opt("save_chain", Path | None, None, "Write the W chain of this run to a TOML file."),
    PRESET,
    opt("save_recipe", Path | None, None, "Write the recipe of this command line (see bary-comp render --help)."),
    setting("exr_type", ExrType, ExrType.half, "EXR pixel type."),
    setting("exr_compression", ExrCompression, ExrCompression.zip, "EXR compression."),
    setting(
        "bit_depth",
        int | None,
        None,
        "Bits per channel: PNG 8|16, TIFF 8|16|32 (float, linear), DPX 8|10|12|16, FFV1 8|16.",
    ),
    setting(
        "png_compression",
        int,
        1,
        "PNG deflate level with SUB prediction: 0-3 ISA-L (fast), 4-9 zlib (smaller files).",
        min=0,
        max=9,
    ),
    setting("jpeg_quality", int, 95, "JPEG quality.", min=1, max=100),
    FPS,
    setting("crf", int, 18, "Constant quality for H.264/H.265/VP9.", min=0, max=63),
    setting(
        "codec",
        CodecName | None,
        None,
        "Video codec (default by container: mp4 h264, mov prores, webm vp9, mkv ffv1).",
    ),
    setting("encoder_preset", str, "medium", "x264/x265 preset."),
    setting("encoder_threads", int, 0, "Video encoder threads (0: the encoder's choice; each holds frames).", min=0),
    setting(
        "encoder_lookahead_frames",
        int | None,
        None,
        "x264/x265 rate-control lookahead in frames (default: the preset's; medium 40).",
        "--encoder-lookahead",
        min=0,
        max=250,
    ),
    setting(
        "jobs",
        int,
        0,
        "Frames in parallel (0: one per core, one more for image files streamed in bands without a halo).",
        "-j",
        "--jobs",
        min=0,
    ),
    opt("scheduler", str | None, None, "Render on a Dask cluster: its scheduler address, e.g. tcp://HOST:8786."),
    opt(
        "use_dask",
        bool,
        False,
        "Render on Dask: $DASK_SCHEDULER_ADDRESS if set, else a local cluster of --jobs worker processes.",
        "--dask",
    ),
    setting("overwrite", bool, False, "Replace existing outputs."),
    setting(
        "skip_existing",
        bool,
        False,
        "Keep existing output frames and render the rest.",
        "--skip-existing",
        "--resume",
    ),
    MAX_PIXELS,
    opt("quiet", bool, False, "No progress bar and no summary line.", "-q", "--quiet"),
    opt("json_summary", bool, False, "Print a JSON summary on stdout.", "--json"),
    opt(
        "list_filters",
        bool,
        False,
        "List every W filter with its parameters and exit.",
        "--list-filters",
        callback=_list_filters,
        is_eager=True,
    ),
    opt("version", bool, False, "Print the version and exit.", "--version", callback=_version, is_eager=True),
)


@command(RENDER)
def render_command(args: Namespace) -> None:
    """Composite C = T1*W + T0*(1-W) per pixel, per channel, per frame."""
    from bary_comp.cli.inputs import inputs_from_args
    from bary_comp.errors import BaryCompError
    from bary_comp.pipeline.plan import make_plan_for

    w_chain = build_chain(args.w_filter, args.chain, args.preset)
    options = render_options(RENDER, args, chain=w_chain)
    try:
        inputs = inputs_from_args(args, options)
        plan = make_plan_for(inputs, args.output, options)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    if args.save_recipe is not None:
        save_command_recipe(args.save_recipe, inputs, options, args.output)
    if args.save_chain is not None:
        from bary_comp import filters

        try:
            filters.save_chain(w_chain, args.save_chain)
        except OSError as exc:
            fail(f"--save-chain: cannot write {args.save_chain} ({exc.strerror})", 1)
    summary = composite(plan, inputs, quiet=args.quiet, scheduler=args.scheduler, use_dask=args.use_dask)
    if args.json_summary:
        import json  # here, not at the top: 3-4 ms of --help

        typer.echo(json.dumps(summary.to_dict(), indent=2))
    if not args.quiet:
        typer.echo(summary.line(), err=True)


render_app = typer.Typer(**APP_SETTINGS)
render_app.command(epilog=EXAMPLES, cls=InputsCommand)(render_command)

tools_app.command("proxy", epilog=PROXY_EPILOG)(proxy_command)

# ``bary-comp WORD ...`` runs the tool WORD when tools_app has a command of that name.
TOOLS = {info.name: tools_app for info in tools_app.registered_commands}
#: The scene stage's commands (bary_comp/cli/scene.py), made from the render command's parameters.
SCENE_COMMANDS = ("scene", "blender-addon")


def main(argv: list[str] | None = None) -> None:
    """Entry point: dispatch ``bary-comp SUBCOMMAND ...`` to the tools, anything else to render."""
    args = sys.argv[1:] if argv is None else list(argv)
    # Frames are the unit of parallelism (--jobs). BLAS threads inside one frame's matrix
    # products (large blurs) would spin on the cores the other frames use; this must be set
    # before numpy loads, and an explicit setting in the environment wins.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    try:
        if args[:1] == ["render"] or is_output_inspect(args):
            recipe_app(args, prog_name="bary-comp", obj=render_app)
        elif args[:1] and args[0] in SCENE_COMMANDS:
            from bary_comp.cli.scene import scene_app  # here: --help need not build its commands

            scene_app(RENDER)(args, prog_name="bary-comp")
        else:
            app = TOOLS.get(args[0], render_app) if args else render_app
            app(args, prog_name="bary-comp")
    except Exception as exc:  # noqa: BLE001 - a user sees one line, a developer can ask for more
        if os.environ.get("BARY_COMP_DEBUG"):
            raise
        typer.echo(
            f"bary-comp: internal error: {type(exc).__name__}: {exc} (BARY_COMP_DEBUG=1 shows the traceback)", err=True
        )
        sys.exit(1)
