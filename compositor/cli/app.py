"""The ``bary-comp`` command line.

``bary-comp T0 T1 W -o OUT`` renders; ``bary-comp inspect|preview|tune|filters ...`` are the
tools beside it. Heavy modules are imported inside the commands, so ``--help`` starts fast.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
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
from compositor.cli.recipe import is_output_inspect, recipe_app, save_command_recipe
from compositor.cli.tools import tools_app
from compositor.pipeline.malloc import keep_freed_memory
from compositor.settings import DEFAULT_MAX_PIXELS, BlendSpace, CodecName, ExrCompression, ExrType, Missing
from compositor.version import __version__

EXAMPLES = """\
Examples:

  bary-comp T0/ T1/ W/ -o out.mp4

  bary-comp shot/t0.####.exr shot/t1.####.exr shot/w.####.exr -o comp/c.####.exr --frames 1001-1048

  bary-comp painting.png T1/ W/ -o out.mov --codec prores4444

  bary-comp T0/ T1/ W/ -o out.mp4 -w "hue=shift_deg=30,saturation=factor=1.6,blur=sigma_px=3"

  bary-comp T0/ T1/ W/ -o out/c.####.png --preset pointillist --blend-space display

Other commands: bary-comp inspect T0 T1 W | preview | tune | filters  (each has --help)
Recipes: bary-comp render shot.toml | inspect OUTPUT  (see bary-comp render --help)
"""


def _version(value: bool) -> None:
    if value:
        typer.echo(f"bary-comp {__version__}")
        raise typer.Exit()


def _list_filters(value: bool) -> None:
    if value:
        import filters

        typer.echo(filters.format_listing())
        raise typer.Exit()


class _Progress:
    """A rich progress bar on stderr (frames, fps, ETA), only on a terminal."""

    def __init__(self, enabled: bool, total: int):
        self.bar = None
        if not enabled:
            return
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self.bar = Progress(
            TextColumn("[bold]bary-comp"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[fps]}"),
            TimeRemainingColumn(),
            console=Console(stderr=True),
            transient=True,
        )
        self.task = self.bar.add_task("render", total=total, fps="")
        self.bar.start()
        import time

        self._start = time.perf_counter()

    def __call__(self, done: int, total: int, frame: int) -> None:
        if self.bar is None:
            return
        import time

        elapsed = time.perf_counter() - self._start
        fps = f"{done / elapsed:.1f} fps" if elapsed > 0 else ""
        self.bar.update(self.task, completed=done, total=total, fps=fps)

    def stop(self) -> None:
        if self.bar is not None:
            self.bar.stop()


class _Cancel(threading.Event):
    signum = signal.SIGINT


def _install_signals(cancel: _Cancel):
    def handler(signum, frame):
        if cancel.is_set():
            from compositor.io.tempfiles import remove_all

            remove_all()
            typer.echo("bary-comp: stopped at once; frames in flight removed", err=True)
            os._exit(128 + signum)
        cancel.signum = signum
        cancel.set()
        typer.echo("bary-comp: stopping after the frames in flight (signal again to stop at once)", err=True)

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    return previous


def render_command(
    t0: T0Arg,
    t1: T1Arg,
    w: WArg,
    output: Annotated[
        str,
        typer.Option(
            "-o",
            "--output",
            help="Output: a pattern (out/c.####.exr, .png, .tif, .jpg, .dpx) or a video (.mp4, .mov, .webm, .mkv).",
            show_default=False,
        ),
    ],
    frames: Annotated[
        str | None, typer.Option(help="Frames to render, a frame set: 1001-1048, 1-100x2, 1,5,9. Default: all.")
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
    display: Annotated[
        str | None, typer.Option(help="OCIO display for display-referred outputs (with --view).")
    ] = None,
    view: Annotated[str | None, typer.Option(help="OCIO view for display-referred outputs (with --display).")] = None,
    w_filter: WFilterOpt = None,
    chain: ChainOpt = None,
    save_chain: Annotated[Path | None, typer.Option(help="Write the W chain of this run to a TOML file.")] = None,
    preset: PresetOpt = None,
    save_recipe: Annotated[
        Path | None, typer.Option(help="Write the recipe of this command line (see bary-comp render --help).")
    ] = None,
    exr_type: Annotated[ExrType, typer.Option(help="EXR pixel type.")] = ExrType.half,
    exr_compression: Annotated[ExrCompression, typer.Option(help="EXR compression.")] = ExrCompression.zip,
    bit_depth: Annotated[
        int | None,
        typer.Option(help="Bits per channel: PNG 8|16, TIFF 8|16|32 (float, linear), DPX 8|10|12|16, FFV1 8|16."),
    ] = None,
    png_compression: Annotated[
        int,
        typer.Option(
            min=0, max=9, help="PNG deflate level with SUB prediction: 0-3 ISA-L (fast), 4-9 zlib (smaller files)."
        ),
    ] = 1,
    jpeg_quality: Annotated[int, typer.Option(min=1, max=100, help="JPEG quality.")] = 95,
    fps: Annotated[float | None, typer.Option(help="Video frame rate (default: input metadata, else 24).")] = None,
    crf: Annotated[int, typer.Option(min=0, max=63, help="Constant quality for H.264/H.265/VP9.")] = 18,
    codec: Annotated[
        CodecName | None,
        typer.Option(help="Video codec (default by container: mp4 h264, mov prores, webm vp9, mkv ffv1)."),
    ] = None,
    encoder_preset: Annotated[str, typer.Option(help="x264/x265 preset.")] = "medium",
    jobs: Annotated[
        int,
        typer.Option(
            "-j",
            "--jobs",
            min=0,
            help="Frames in parallel (0: one per core, one more for image files streamed in bands).",
        ),
    ] = 0,
    scheduler: Annotated[
        str | None, typer.Option(help="Render on a Dask cluster: its scheduler address, e.g. tcp://HOST:8786.")
    ] = None,
    use_dask: Annotated[
        bool,
        typer.Option(
            "--dask",
            help="Render on Dask: $DASK_SCHEDULER_ADDRESS if set, else a local cluster of --jobs worker processes.",
        ),
    ] = False,
    overwrite: Annotated[bool, typer.Option(help="Replace existing outputs.")] = False,
    skip_existing: Annotated[
        bool, typer.Option("--skip-existing", "--resume", help="Keep existing output frames and render the rest.")
    ] = False,
    max_pixels: MaxPixelsOpt = DEFAULT_MAX_PIXELS,
    quiet: Annotated[bool, typer.Option("-q", "--quiet", help="No progress bar and no summary line.")] = False,
    json_summary: Annotated[bool, typer.Option("--json", help="Print a JSON summary on stdout.")] = False,
    list_filters: Annotated[
        bool,
        typer.Option(
            "--list-filters",
            callback=_list_filters,
            is_eager=True,
            help="List every W filter with its parameters and exit.",
        ),
    ] = False,
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
) -> None:
    """Composite C = T1*W + T0*(1-W) per pixel, per channel, per frame."""
    from compositor.errors import BaryCompError
    from compositor.pipeline.inputs import three_inputs
    from compositor.pipeline.options import RenderOptions
    from compositor.pipeline.plan import make_plan
    from compositor.pipeline.runner import run_plan

    w_chain = build_chain(w_filter or [], chain, preset or [])
    options = RenderOptions(
        frames=frames,
        missing=missing.value,
        t0_layer=t0_layer,
        t1_layer=t1_layer,
        w_layer=w_layer,
        t0_colorspace=t0_colorspace,
        t1_colorspace=t1_colorspace,
        w_colorspace=w_colorspace,
        ocio=str(ocio) if ocio else None,
        blend_space=blend_space.value,
        working_space=working_space,
        clamp_w=clamp_w,
        display=display,
        view=view,
        chain=w_chain,
        exr_type=exr_type.value,
        exr_compression=exr_compression.value,
        bit_depth=bit_depth,
        png_compression=png_compression,
        jpeg_quality=jpeg_quality,
        fps=fps,
        crf=crf,
        codec=codec.value if codec else None,
        encoder_preset=encoder_preset,
        jobs=jobs,
        overwrite=overwrite,
        skip_existing=skip_existing,
        max_pixels=max_pixels,
        video_start=video_start,
        video_fps=video_fps,
    )
    try:
        plan = make_plan(t0, t1, w, output, options)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    if save_recipe is not None:
        save_command_recipe(save_recipe, three_inputs(t0, t1, w, options), options, output)
    if save_chain is not None:
        import filters

        try:
            filters.save_chain(w_chain, save_chain)
        except OSError as exc:
            fail(f"--save-chain: cannot write {save_chain} ({exc.strerror})", 1)
    cancel = _Cancel()
    previous = _install_signals(cancel)
    bar = _Progress(not quiet and sys.stderr.isatty(), len(plan.frames))
    try:
        address = scheduler or (os.environ.get("DASK_SCHEDULER_ADDRESS") if use_dask else None)
        if address or use_dask:
            from compositor.pipeline.distributed import run_distributed

            summary = run_distributed(plan, (t0, t1, w), scheduler=address, progress=bar, cancel=cancel)
        else:
            summary = run_plan(plan, progress=bar, cancel=cancel)
    except BaryCompError as exc:
        bar.stop()
        fail(str(exc), exc.exit_code)
    finally:
        bar.stop()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    if json_summary:
        typer.echo(json.dumps(summary.to_dict(), indent=2))
    if not quiet:
        typer.echo(summary.line(), err=True)


render_app = typer.Typer(**APP_SETTINGS)
render_app.command(epilog=EXAMPLES)(render_command)

SUBCOMMANDS = ("inspect", "preview", "tune", "filters")


def main(argv: list[str] | None = None) -> None:
    """Entry point: dispatch ``bary-comp SUBCOMMAND ...`` to the tools, anything else to render."""
    args = sys.argv[1:] if argv is None else list(argv)
    # Frames are the unit of parallelism (--jobs). BLAS threads inside one frame's matrix
    # products (large blurs) would spin on the cores the other frames use; this must be set
    # before numpy loads, and an explicit setting in the environment wins.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    # Before any library starts a thread: threads created later share one malloc arena.
    keep_freed_memory()
    try:
        if args[:1] == ["render"] or is_output_inspect(args):
            recipe_app(args, prog_name="bary-comp", obj=render_app)
        elif args and args[0] in SUBCOMMANDS:
            tools_app(args, prog_name="bary-comp")
        else:
            render_app(args, prog_name="bary-comp")
    except Exception as exc:  # noqa: BLE001 - a user sees one line, a developer can ask for more
        if os.environ.get("BARY_COMP_DEBUG"):
            raise
        typer.echo(
            f"bary-comp: internal error: {type(exc).__name__}: {exc} (BARY_COMP_DEBUG=1 shows the traceback)", err=True
        )
        sys.exit(1)
