"""The command-line parameters of ``bary-comp`` and its tools, each defined once.

A command lists the parameters it takes (:func:`command` gives its function that signature, which
Typer reads); the parameters marked ``setting`` are fields of ``RenderOptions`` of the same name,
and :func:`render_options` and :func:`render_args` map between the two, so a new setting is one
``Param`` and one entry in a command's list.
"""

from __future__ import annotations

import inspect
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from types import SimpleNamespace as Namespace
from typing import Any

import typer
from typer.core import TyperCommand

from bary_comp.pipeline.malloc import keep_freed_memory
from bary_comp.settings import (
    DEFAULT_CELL_PX,
    DEFAULT_FOV_DEG,
    DEFAULT_MAX_PIXELS,
    DEFAULT_PIXEL_FILTER_PX,
    DEFAULT_SCENE_SAMPLES,
    DEFAULT_TILT_DEG,
    BlendSpace,
    Completion,
    LightRig,
    Missing,
    PaintingSpace,
    Projection,
    RampBasis,
    SceneEngine,
    SceneLights,
    WeightPolicy,
)

APP_SETTINGS: dict[str, Any] = dict(
    add_completion=False,
    rich_markup_mode=None,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

REQUIRED = inspect.Parameter.empty  # the default of a parameter without one


@dataclass(frozen=True)
class Param:
    """One parameter of a command: its Python name, type, default and help; its flags (default
    ``--name-with-dashes``); further ``typer.Option`` keywords; and whether it is the
    ``RenderOptions`` field of the same name (``setting``)."""

    name: str
    type: Any
    default: Any
    help: str
    decls: tuple[str, ...] = ()
    setting: bool = False
    argument: bool = False
    typer_kw: Mapping[str, Any] = field(default_factory=dict)
    scene: bool = False  # the SceneOptions field of the same name (bary-comp scene)

    def parameter(self) -> inspect.Parameter:
        # Typer's older spelling, the declaration as the default (``x: int = Option(1, ...)``),
        # costs --help less than ``Annotated`` (1.3 ms less for the 120 parameters of all commands).
        make = typer.Argument if self.argument else typer.Option
        default = ... if self.default is REQUIRED else self.default
        info = make(default, *self.decls, help=self.help, **self.typer_kw)
        return inspect.Parameter(self.name, inspect.Parameter.KEYWORD_ONLY, default=info, annotation=self.type)

    def flags(self, value: Any) -> list[str]:
        """The command-line words that give this parameter ``value``."""
        long = next((d for d in self.decls if d.startswith("--")), "--" + self.name.replace("_", "-"))
        if "/" in long:  # a --on/--off pair
            on, off = long.split("/")
            return [on.strip() if value else off.strip()]
        return [long, str(value)]


def opt(name: str, type_: Any, default: Any, help: str, *decls: str, **typer_kw: Any) -> Param:
    """An option of the command alone; ``default`` ``REQUIRED`` makes it required."""
    return Param(name, type_, default, help, decls, False, False, typer_kw)


def setting(name: str, type_: Any, default: Any, help: str, *decls: str, **typer_kw: Any) -> Param:
    """An option that sets the RenderOptions field of the same name."""
    return Param(name, type_, default, help, decls, True, False, typer_kw)


def scene_setting(name: str, type_: Any, default: Any, help: str, *decls: str, **typer_kw: Any) -> Param:
    """An option of ``bary-comp scene`` that sets the SceneOptions field of the same name."""
    return Param(name, type_, default, help, decls, False, False, typer_kw, scene=True)


def command(params: Sequence[Param]) -> Callable[[Callable[[Namespace], None]], Callable[..., None]]:
    """Give ``body(args)`` the signature of ``params``: Typer builds the command from it and
    calls it with every parameter by name; ``body`` gets them as the attributes of ``args``."""

    def wrap(body: Callable[[Namespace], None]) -> Callable[..., None]:
        def run(**values: Any) -> None:
            # Before any library starts a thread (threads created later share one malloc arena);
            # here rather than at start-up, as ctypes alone costs --help 5-10 ms.
            keep_freed_memory()
            body(Namespace(**values))

        run.__signature__ = inspect.Signature([p.parameter() for p in params])  # type: ignore[attr-defined]
        run.__doc__ = body.__doc__
        run.__name__ = body.__name__
        return run

    return wrap


def _plain(value: Any) -> Any:
    """An option's value as RenderOptions has always held it: an enum's value, a path as text."""
    if isinstance(value, Enum):
        return value.value
    if isinstance(value, Path):
        return str(value)
    return value


def render_options(params: Sequence[Param], args: Namespace, **extra: Any):
    """RenderOptions from a command's settings, plus ``extra`` fields (the W chain)."""
    from bary_comp.pipeline.options import RenderOptions

    settings = {p.name: _plain(getattr(args, p.name)) for p in params if p.setting}
    return RenderOptions(**settings, **extra)


def render_args(params: Sequence[Param], options) -> list[str]:
    """The render command's options that give these settings (those that differ from the default)."""
    from bary_comp.pipeline.options import RenderOptions

    default = RenderOptions()
    args: list[str] = []
    for p in params:
        value = getattr(options, p.name)
        if value is not None and value != getattr(default, p.name):
            args += p.flags(value)
    return args


#: Joins the two words of ``--light T1 W`` into one value (no command-line word holds a NUL).
TWO_WORDS = "\0"
LIGHT_NAME = r"[\w.-]+"  # letters, digits, _ . -
ONE_WORD_LIGHT = re.compile(rf"({LIGHT_NAME})=([^,]+),([^,]+)")  # --light NAME=T1,W


def join_light_words(argv: Sequence[str]) -> list[str]:
    """``--light T1 W`` as ``--light T1<NUL>W``: click gives an option a fixed number of words,
    and ``--light`` takes two, or one in the form ``NAME=T1,W``."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        word = argv[i]
        if word == "--":
            return out + list(argv[i:])
        out.append(word)
        i += 1
        if word != "--light" or i >= len(argv):
            continue
        first = argv[i]
        two = i + 1 < len(argv) and not argv[i + 1].startswith("-") and not ONE_WORD_LIGHT.fullmatch(first)
        out.append(first + TWO_WORDS + argv[i + 1] if two else first)
        i += 2 if two else 1
    return out


class InputsCommand(TyperCommand):
    """A command that takes the input forms (``--light``, see join_light_words)."""

    def parse_args(self, ctx, args):
        return super().parse_args(ctx, join_light_words(args))


# The inputs: the paths, and the options that say which form they take (bary_comp/cli/inputs.py).
INPUTS_ARG = Param(
    "inputs",
    list[str],
    REQUIRED,
    "T0 T1 W: the shadow-type painting T0, the lit painting T1 and the weights render W, each a directory, "
    "a sequence pattern, a still image or a video. With --light: T0 alone. With --w-layers: T0 and the "
    "multilayer W. With --ramp: the paintings P0 ... P(N-1), then W.",
    argument=True,
    typer_kw={"metavar": "INPUTS", "show_default": False},
)
INPUT_FORMS = (
    opt(
        "light",
        list[str] | None,
        None,
        "A light over T0: its lit painting and its weights render (repeatable; C = T0 + sum of W_i*(T1_i - T0)). "
        "Named 1, 2, ... by position, or NAME=T1 W, or in one word NAME=T1,W.",
        metavar="[NAME=]T1 W",
    ),
    opt(
        "light_filter",
        list[str] | None,
        None,
        "One light's own W chain, in -w's syntax (repeatable, applied in order); -w, --chain and --preset "
        "apply to every light without one.",
        metavar="NAME=CHAIN",
    ),
    opt(
        "light_layer",
        list[str] | None,
        None,
        "EXR part or layer of one light's painting or weight (repeatable; default: --t1-layer, --w-layer).",
        metavar="NAME:painting=LAYER|NAME:weight=LAYER",
    ),
    opt(
        "light_colorspace",
        list[str] | None,
        None,
        "Colour space of one light's painting or weight (repeatable; default: --t1-colorspace, --w-colorspace).",
        metavar="NAME:painting=SPACE|NAME:weight=SPACE",
    ),
    setting(
        "weights",
        WeightPolicy,
        WeightPolicy.normalize,
        "Several lights, where a channel's weights sum past 1: divide them by their sum (C stays inside the box "
        "of the paintings), clamp each to [0, 1] only, or no limit (HDR extrapolation).",
    ),
    opt(
        "w_layers",
        str | None,
        None,
        "Light groups: one light per layer or part of the multilayer W whose name matches GLOB, named by what "
        "* matched (e.g. 'Combined_*' for Blender's ViewLayer.Combined_<group>).",
        metavar="GLOB",
    ),
    opt(
        "paintings",
        str | None,
        None,
        "With --w-layers: each light's lit painting, {light} standing for its name, e.g. 'T1_{light}/'.",
        metavar="TEMPLATE",
    ),
    opt(
        "ramp",
        bool,
        False,
        "The inputs are a tonal ramp P0 ... P(N-1) W: C = sum of B_k(W)*P_k, P0 at W = 0, P(N-1) at W = 1.",
        "--ramp",
    ),
    opt(
        "knots",
        str | None,
        None,
        "With --ramp: the W value of each painting, increasing, e.g. 0,0.4,1 (default: evenly spaced).",
    ),
    opt(
        "basis",
        RampBasis,
        RampBasis.linear,
        "With --ramp: piecewise-linear hats (each painting exactly at its knot) or Bernstein polynomials (smooth).",
    ),
)

# How the inputs are read and blended: the same in the render command and every tool.
INPUTS = (
    setting(
        "missing",
        Missing,
        Missing.error,
        "Gaps inside a sequence, frames past a video's ends: error, hold the previous (nearest) frame, or black.",
    ),
    setting(
        "video_start",
        int | None,
        None,
        "Frame number of a video input's first frame (default: the first frame of the image-sequence inputs, else 1).",
    ),
    setting(
        "video_fps",
        float | None,
        None,
        "A fixed frame rate for video inputs: numbers a variable-rate video's frames in order (default: the video's own constant rate).",
    ),
    setting("t0_layer", str | None, None, "EXR part or layer of T0 (default: RGB(A) of the first part)."),
    setting("t1_layer", str | None, None, "EXR part or layer of T1."),
    setting("w_layer", str | None, None, "EXR part or layer of W, e.g. diffuse."),
    setting(
        "t0_colorspace",
        str | None,
        None,
        "Colour space of T0 (an OCIO name); default from metadata or convention.",
    ),
    setting("t1_colorspace", str | None, None, "Colour space of T1."),
    setting("w_colorspace", str | None, None, "Colour space of W (Raw: take the values as they are)."),
    setting("ocio", Path | None, None, "OCIO config file (default: $OCIO, else OIIO's built-in config)."),
    setting(
        "blend_space",
        BlendSpace,
        BlendSpace.linear,
        "Blend scene-linear values (as Nuke, Blender) or sRGB-encoded values (as a plain After Effects project).",
    ),
    setting(
        "working_space",
        str | None,
        None,
        "OCIO colour space to blend in (default: the inputs' own primaries).",
    ),
)
CLAMP_W = setting("clamp_w", bool, True, "Clamp W to [0, 1] per channel after the filters.", "--clamp-w/--no-clamp-w")
DISPLAY_VIEW = (
    setting("display", str | None, None, "OCIO display for display-referred outputs (with --view)."),
    setting("view", str | None, None, "OCIO view for display-referred outputs (with --display)."),
)
FPS = setting("fps", float | None, None, "Video frame rate (default: input metadata, else 24).")
MAX_PIXELS = setting("max_pixels", int, DEFAULT_MAX_PIXELS, "Refuse images larger than this many pixels.", min=1)

# The W chain: --chain, then --preset, then -w (build_chain); not a setting until built.
W_FILTER = opt(
    "w_filter",
    list[str] | None,
    None,
    "W filter chain in FFmpeg syntax, e.g. hue=shift_deg=30,blur=sigma_px=2 (repeatable, applied in order).",
    "-w",
    "--w-filter",
)
CHAIN_FILE = opt("chain", Path | None, None, "Load a W chain from a TOML file (applied first).")
PRESET = opt(
    "preset", list[str] | None, None, "A W preset: greenish, vivid, soft, pointillist, ink, watercolour (repeatable)."
)


# Per-object settings, shared by the proxy and scene stages (bary_comp/objects.py).
OBJECT = opt(
    "object",
    list[str] | None,
    None,
    "Settings of one object (repeatable): NAME:key=value[:key=value...]; NAME ends at the first ':'. Keys: "
    "shape=inflate|flat|ground, relief_px, round (0-1), motion=none|sway|bob|ripple, amplitude_px, period_frames, "
    "and the scene's reflection, transmission, ior, fresnel, colour.",
    metavar="NAME:key=value",
)


# How masks become a proxy (bary-comp proxy, and bary-comp scene given masks: bary_comp/proxy/).
PROXY_SHAPE: tuple[Param, ...] = (
    opt("labels", Path | None, None, "The TOML that names a label image's colours (see docs/proxy.md)."),
    opt("order", str | None, None, "Depth order, nearest first, every object: a,b,c (default: a PSD's layer order)."),
    opt("ignore", list[str] | None, None, "Leave this object (layer, mask, label) out (repeatable).", metavar="NAME"),
    opt(
        "camera_tilt_deg",
        float,
        DEFAULT_TILT_DEG,
        "How far the camera looks down, in degrees (negative: up); a ground must lie below the horizon it gives.",
    ),
    opt("fov_deg", float, DEFAULT_FOV_DEG, "Vertical field of view of the camera, in degrees."),
    opt("orthographic", bool, False, "An orthographic camera (no perspective).", "--orthographic"),
    opt(
        "cell_px", int, DEFAULT_CELL_PX, "Grid cells inside each mesh, in pixels (fewer triangles when larger).", min=1
    ),
    opt("completion", Completion, Completion.hull, "What an object gets where a nearer one hides part of it."),
)


def fail(message: str, code: int) -> None:
    """One line on stderr, then the exit code."""
    typer.echo(f"bary-comp: error: {message}", err=True)
    raise typer.Exit(code)


def build_chain(w_filter: list[str] | None, chain_file: Path | None, presets: list[str] | None):
    """The W chain from --chain, then --preset, then -w, in that order."""
    from bary_comp import filters

    try:
        chain = filters.Chain([])
        if chain_file is not None:
            chain = chain + filters.load_chain(chain_file)
        for name in presets or []:
            chain = chain + filters.preset(name)
        for text in w_filter or []:
            chain = chain + filters.parse(text)
    except filters.FilterError as exc:
        raise typer.BadParameter(str(exc), param_hint="-w/--w-filter, --preset or --chain") from None
    return chain


# bary-comp scene: the scene, its paintings and how Blender renders the passes (SceneOptions,
# bary_comp/recipe/scene_model.py: the defaults are its own); the composite's options are the
# render command's.
SCENE_ARG = Param(
    "scene",
    str | None,
    None,
    "The proxy scene: a .blend, .glb/.gltf, .obj, .fbx or USD file, or a recipe (.toml) with a [scene] table.",
    argument=True,
    typer_kw={"metavar": "SCENE", "show_default": False},
)
SCENE_OUTPUT = opt(
    "output",
    str | None,
    None,
    "Also composite the passes into this output (a pattern such as comp/c.####.exr, or a video).",
    "-o",
    "--output",
)
SCENE = (
    scene_setting(
        "t0_painting", str | None, None, "The shadow painting T0 (a still image) projected onto the proxies."
    ),
    scene_setting("t1_painting", str | None, None, "The lit painting T1 (a still image)."),
    scene_setting(
        "t0_painting_colorspace",
        PaintingSpace | None,
        None,
        "How Blender decodes T0's painting (default: from its metadata, else sRGB for PNG/JPEG, linear for EXR).",
    ),
    scene_setting("t1_painting_colorspace", PaintingSpace | None, None, "How Blender decodes T1's painting."),
    opt(
        "light_painting",
        list[str] | None,
        None,
        "A light's own lit painting, rendered as T1_<light> (repeatable; with --lights separate).",
        metavar="LIGHT=FILE",
    ),
    scene_setting(
        "passes",
        str | None,
        None,
        "Write the passes here: DIR/T0/T0.####.exr, DIR/T1/, DIR/W/ (and W_<light>/ ...) and DIR/shot.toml, "
        "the recipe that composites them (default: a folder in the cache).",
        metavar="DIR",
    ),
    scene_setting(
        "cache",
        str | None,
        None,
        "The cache of rendered frames (default: $XDG_CACHE_HOME/bary-comp/scene-cache); on shared storage for a farm.",
        metavar="DIR",
    ),
    scene_setting("engine", SceneEngine, SceneEngine.cycles, "Render engine (EEVEE: previews only)."),
    scene_setting("samples", int, DEFAULT_SCENE_SAMPLES, "Samples per pixel of every pass without its own.", min=1),
    scene_setting("t0_samples", int | None, None, "Samples per pixel of T0.", min=1),
    scene_setting("t1_samples", int | None, None, "Samples per pixel of T1 (and the lights' own T1).", min=1),
    scene_setting("w_samples", int | None, None, "Samples per pixel of W (and its parts).", min=1),
    scene_setting("seed", int, 0, "Cycles' noise seed.", min=0),
    scene_setting(
        "animated_seed",
        bool,
        False,
        "A seed per frame (the noise moves; no two frames share a render).",
        "--animated-seed",
    ),
    opt("resolution", str | None, None, "Render size WIDTHxHEIGHT (default: the scene's).", metavar="WxH"),
    scene_setting("camera", str | None, None, "The render camera (default: the scene's camera)."),
    scene_setting(
        "pixel_filter_px",
        float,
        DEFAULT_PIXEL_FILTER_PX,
        "Width of the pixel filter in pixels (0: none).",
        "--pixel-filter",
        min=0,
    ),
    scene_setting("threads", int, 0, "Blender's render threads (0: one per core).", min=0),
    scene_setting(
        "projection",
        Projection,
        Projection.camera,
        "Project the paintings from the render camera at every frame, or (sticky) from --projection-camera at "
        "--projection-frame onto the objects' rest positions, so moving objects carry their texture.",
    ),
    scene_setting("projection_camera", str | None, None, "Sticky projection: the camera (default: the render camera)."),
    scene_setting("projection_frame", int | None, None, "Sticky projection: the frame (default: the first rendered)."),
    OBJECT,
    scene_setting(
        "lights",
        SceneLights,
        SceneLights.combined,
        "separate: also one W per light (W_<light>/) and W_world/, summing to W; shot.toml composites them as lights.",
    ),
    scene_setting("caustics", bool, False, "Let Cycles trace caustics (reflective and refractive).", "--caustics"),
    scene_setting(
        "light_rig",
        LightRig | None,
        None,
        "A light added to W: sun-arc, a key sun moving across the scene over its frames, or none "
        "(default: sun-arc when the scene has no light, none otherwise).",
    ),
    opt("blender", str | None, None, "A Blender executable (default: --setup's environment, else blender on PATH)."),
    opt("blender_python", str | None, None, "A Python that has the bpy module (Blender as a module).", metavar="PATH"),
    opt(
        "setup",
        bool,
        False,
        "Install Blender as the bpy module (5.0.1, for Python 3.11) into the user cache folder with pip, then exit "
        "(or go on to render SCENE).",
        "--setup",
    ),
    opt(
        "pip_option",
        list[str] | None,
        None,
        "An option for --setup's pip install (repeatable), e.g. --pip-option=--find-links=/wheels; pip's "
        "environment (PIP_FIND_LINKS, PIP_INDEX_URL ...) applies as well.",
        metavar="OPTION",
    ),
)

# bary-comp blender-addon
ADDON = (
    opt("output", Path, REQUIRED, "The add-on's zip file.", "-o", "--output", show_default=False),
    opt("overwrite", bool, False, "Replace an existing file."),
)
