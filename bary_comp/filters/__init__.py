"""W filters for bary-comp: functions of the weight map W of ``C = T1*W + T0*(1-W)``.

Each filter is a frozen dataclass (``Hue(shift_deg=30)``) with a function twin
(``hue(w, shift_deg=30, ctx=None)``); chains are :class:`Chain`, written in FFmpeg filtergraph
syntax (:func:`parse`, ``str(chain)``) or TOML files (:func:`load_chain`, :func:`save_chain`).
Heavy modules (OpenCV) load on first use only.

Rules shared by every filter: W is ``H x W x C`` with C in (1, 3); any floating-point dtype is
accepted (float16/32/64) and the result is always a new float32 array of the same shape (the
input is never modified); integer, bool or other shapes are a FilterError. NaN/Inf never raise
or warn and do not spread: finite input pixels give finite output pixels and NaN pixels stay
NaN (each filter's docstring says what it does with them and with +/-Inf).

Note: the function twins shadow the submodules of the same name as package attributes
(``filters.hue`` is the function); import submodule contents with
``from filters.dither import error_diffuse``.
"""

from __future__ import annotations

from .bands import run_in_bands
from .base import DEFAULT_CONTEXT, REC709_TO_XYZ, Filter, Footprint, FrameContext

# Classes and their function twins last, so the functions win over same-named submodules.
from .blur import Blur, blur
from .chain import Chain
from .chainfile import dumps_chain, load_chain, loads_chain, save_chain
from .denoise import Denoise, denoise
from .denoise_temporal import DenoiseTemporal, denoise_temporal
from .dither import Dither, dither
from .edges import DarkenEdges, darken_edges
from .errors import FilterError
from .grain import Grain, grain
from .granulate import Granulate, granulate
from .halftone import Halftone, halftone
from .hue import Hue, hue
from .listing import describe, describe_all, describe_presets, format_listing
from .paper import Paper, paper
from .params import Param, ParamFilter, params_of
from .parse import parse
from .presets import PRESETS, preset
from .regions import Regions, regions
from .registry import FILTER_CLASSES, REGISTRY
from .saturation import Saturation, saturation
from .temporal import Temporal, temporal
from .tone import (
    Clamp,
    Contrast,
    Gamma,
    Invert,
    Levels,
    Posterize,
    Ramp,
    clamp,
    contrast,
    gamma,
    invert,
    levels,
    posterize,
    ramp,
)

__all__ = [
    "DEFAULT_CONTEXT",
    "FILTER_CLASSES",
    "PRESETS",
    "REC709_TO_XYZ",
    "REGISTRY",
    "Blur",
    "Chain",
    "Clamp",
    "Contrast",
    "Denoise",
    "DenoiseTemporal",
    "DarkenEdges",
    "Dither",
    "Filter",
    "FilterError",
    "Footprint",
    "FrameContext",
    "Gamma",
    "Grain",
    "Granulate",
    "Halftone",
    "Hue",
    "Invert",
    "Levels",
    "Paper",
    "Param",
    "ParamFilter",
    "Posterize",
    "Ramp",
    "Regions",
    "Saturation",
    "Temporal",
    "blur",
    "clamp",
    "contrast",
    "denoise",
    "denoise_temporal",
    "darken_edges",
    "describe",
    "describe_all",
    "describe_presets",
    "dither",
    "dumps_chain",
    "format_listing",
    "gamma",
    "grain",
    "granulate",
    "halftone",
    "hue",
    "invert",
    "levels",
    "load_chain",
    "loads_chain",
    "paper",
    "params_of",
    "parse",
    "posterize",
    "preset",
    "ramp",
    "regions",
    "run_in_bands",
    "saturation",
    "save_chain",
    "temporal",
]
