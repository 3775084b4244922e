"""Which colour space each input is in, and which space the blend is done in.

Rules, in order, for an input:
1. ``--t0-colorspace`` / ``--t1-colorspace`` / ``--w-colorspace`` when given;
2. the file's own metadata: ``oiio:ColorSpace``, or EXR ``chromaticities`` (a linear space with
   those primaries; when the OCIO config has none, the file's own primaries, converted by a
   matrix: ``file_primaries``);
3. convention: EXR, HDR and float TIFF are scene-linear Rec.709; PNG, JPEG, integer TIFF and the
   rest are sRGB.
A video's space follows from its stream's transfer and primaries tags instead of 2 and 3 (see
``images.video_probe``); a video whose tags name no supported space needs step 1.

The working space of a linear blend is the linear space with the inputs' own primaries, so three
inputs that agree are never converted. When they disagree, T1's primaries are used. It is never
the config's ``scene_linear`` role unless asked for with ``--working-space``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from bary_comp.colour.config import LINEAR_REC709, SRGB, ColourConfig
from bary_comp.colour.file_primaries import METHOD, FilePrimaries, check
from bary_comp.errors import InputError
from bary_comp.io.probe import ImageProps
from bary_comp.io.video_probe import VideoProps
from bary_comp.settings import BlendSpace

_LINEAR_BY_CONVENTION = {"openexr", "hdr", "rgbe"}
_PREFER_LINEAR = (LINEAR_REC709, "ACEScg", "ACES2065-1", "Linear P3-D65", "Linear Rec.2020")
_PREFER_SRGB = (SRGB, "sRGB Encoded AP1", "sRGB Encoded P3-D65")


@dataclass(frozen=True)
class SpaceChoice:
    """A colour space and why it was chosen (shown in summaries)."""

    name: str
    reason: str

    def __str__(self) -> str:
        return f"{self.name} ({self.reason})"


def detect_input_space(props: ImageProps, cfg: ColourConfig, override: str | None, option: str) -> SpaceChoice:
    if override:
        return SpaceChoice(cfg.resolve(override, option=option), option)
    if isinstance(props, VideoProps):
        if props.colour_problem:
            raise InputError(f"{props.colour_problem}; give its colour space with {option}", path=props.path)
        assert props.colorspace is not None, "a video's colour space is known unless it has a colour problem"
        return SpaceChoice(props.colorspace, "video " + props.colour_notes[-1])  # the transfer's note
    if props.colorspace:
        names = cfg.names()
        resolved = cfg.cfg.resolve(props.colorspace)
        if resolved in names:
            return SpaceChoice(resolved, f"metadata oiio:ColorSpace={props.colorspace}")
    if props.chromaticities and props.format_name == "openexr":
        found = cfg.space_with(props.chromaticities, linear=True, prefer=_PREFER_LINEAR)
        if found:
            return SpaceChoice(found, "metadata EXR chromaticities")
        problem = check(props.chromaticities)
        if problem:
            raise InputError(
                f"its EXR chromaticities {props.chromaticities} are no usable primaries ({problem}); "
                f"give its colour space with {option}",
                path=props.path,
            )
        own = FilePrimaries(props.chromaticities)
        return SpaceChoice(own.name, f"metadata EXR chromaticities, which no space of the OCIO config has: {METHOD}")
    is_float = any(t in ("half", "float", "double") for t in props.parts[0].channel_types)
    if props.format_name in _LINEAR_BY_CONVENTION or (props.format_name == "tiff" and is_float):
        return SpaceChoice(LINEAR_REC709, f"convention for {props.format_name} {'float' if is_float else ''}".strip())
    return SpaceChoice(SRGB, f"convention for {props.format_name}")


def linear_counterpart(name: str, cfg: ColourConfig) -> str:
    if cfg.is_linear(name):
        return name
    chroma = cfg.chromaticities(name)
    if chroma:
        found = cfg.space_with(chroma, linear=True, prefer=_PREFER_LINEAR)
        if found:
            return found
    return LINEAR_REC709


def srgb_counterpart(name: str, cfg: ColourConfig) -> str:
    chroma = cfg.chromaticities(name)
    if chroma:
        found = cfg.space_with(chroma, linear=False, prefer=_PREFER_SRGB)
        if found:
            return found
    return SRGB


def choose_working_space(
    inputs: Mapping[str, SpaceChoice],
    cfg: ColourConfig,
    blend_space: BlendSpace | str,  # compared by value: a StrEnum member or its name
    override: str | None,
    *,
    prefer: str = "T1",
) -> SpaceChoice:
    """The space of the blend; when the inputs' primaries disagree, ``prefer``'s (the first
    painting's label)."""
    if override:
        return SpaceChoice(cfg.resolve(override, option="--working-space"), "--working-space")
    colour_inputs = {k: v for k, v in inputs.items() if not cfg.is_data(v.name)}
    linear = {k: linear_counterpart(v.name, cfg) for k, v in colour_inputs.items()}
    distinct = set(linear.values())
    if not distinct:
        lin, why = LINEAR_REC709, "no input has colour primaries"
    elif len(distinct) == 1:
        lin, why = distinct.pop(), "the inputs' own primaries"
    else:
        lin = linear.get(prefer) or next(iter(linear.values()))
        why = f"the inputs disagree; {prefer}'s primaries"
    if blend_space == "linear":
        return SpaceChoice(lin, f"linear blend in {why}")
    # A display blend works on sRGB-encoded values: what an After Effects project that is not
    # linearised blends.
    return SpaceChoice(srgb_counterpart(lin, cfg), f"display blend in {why}")
