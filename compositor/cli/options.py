"""Command-line options shared by ``bary-comp`` and its tools (same names, same help)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from compositor.settings import BlendSpace, Missing

APP_SETTINGS: dict[str, Any] = dict(
    add_completion=False,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


# Arguments and options shared by the render command and the tools.
T0Arg = Annotated[
    str,
    typer.Argument(
        help="T0, the shadow-type painting: a directory, a sequence pattern or a still image.", show_default=False
    ),
]
T1Arg = Annotated[str, typer.Argument(help="T1, the lit painting (same forms as T0).", show_default=False)]
WArg = Annotated[str, typer.Argument(help="W, the weights render (same forms as T0).", show_default=False)]
MissingOpt = Annotated[Missing, typer.Option(help="Gaps inside a sequence: error, hold the previous frame, or black.")]
T0Layer = Annotated[str | None, typer.Option(help="EXR part or layer of T0 (default: RGB(A) of the first part).")]
T1Layer = Annotated[str | None, typer.Option(help="EXR part or layer of T1.")]
WLayer = Annotated[str | None, typer.Option(help="EXR part or layer of W, e.g. diffuse.")]
T0Space = Annotated[
    str | None, typer.Option(help="Colour space of T0 (an OCIO name); default from metadata or convention.")
]
T1Space = Annotated[str | None, typer.Option(help="Colour space of T1.")]
WSpace = Annotated[str | None, typer.Option(help="Colour space of W (Raw: take the values as they are).")]
OcioOpt = Annotated[Path | None, typer.Option(help="OCIO config file (default: $OCIO, else OIIO's built-in config).")]
BlendOpt = Annotated[
    BlendSpace,
    typer.Option(
        help="Blend scene-linear values (as Nuke, Blender) or sRGB-encoded values (as a plain After Effects project)."
    ),
]
WorkingOpt = Annotated[
    str | None, typer.Option(help="OCIO colour space to blend in (default: the inputs' own primaries).")
]
ClampOpt = Annotated[
    bool, typer.Option("--clamp-w/--no-clamp-w", help="Clamp W to [0, 1] per channel after the filters.")
]
MaxPixelsOpt = Annotated[int, typer.Option(min=1, help="Refuse images larger than this many pixels.")]
WFilterOpt = Annotated[
    list[str] | None,
    typer.Option(
        "-w",
        "--w-filter",
        help="W filter chain in FFmpeg syntax, e.g. hue=shift_deg=30,blur=sigma_px=2 (repeatable, applied in order).",
    ),
]
ChainOpt = Annotated[Path | None, typer.Option(help="Load a W chain from a TOML file (applied first).")]
VideoStartOpt = Annotated[
    int | None,
    typer.Option(
        help="Frame number of a video input's first frame (default: the first frame of the image-sequence inputs, else 1)."
    ),
]
VideoFpsOpt = Annotated[
    float | None,
    typer.Option(
        help="A fixed frame rate for video inputs: numbers a variable-rate video's frames in order (default: the video's own constant rate)."
    ),
]
PresetOpt = Annotated[
    list[str] | None,
    typer.Option(help="A W preset: greenish, vivid, soft, pointillist, ink, watercolour (repeatable)."),
]


def fail(message: str, code: int) -> None:
    """One line on stderr, then the exit code."""
    typer.echo(f"bary-comp: error: {message}", err=True)
    raise typer.Exit(code)


def build_chain(w_filter: list[str], chain_file: Path | None, presets: list[str]):
    """The W chain from --chain, then --preset, then -w, in that order."""
    import filters

    try:
        chain = filters.Chain([])
        if chain_file is not None:
            chain = chain + filters.load_chain(chain_file)
        for name in presets:
            chain = chain + filters.preset(name)
        for text in w_filter:
            chain = chain + filters.parse(text)
    except filters.FilterError as exc:
        raise typer.BadParameter(str(exc), param_hint="-w/--w-filter, --preset or --chain") from None
    return chain
