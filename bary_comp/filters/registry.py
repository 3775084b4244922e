"""Filter name -> class."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from .blur import Blur
from .denoise import Denoise
from .denoise_temporal import DenoiseTemporal
from .dither import Dither
from .edges import DarkenEdges
from .grain import Grain
from .granulate import Granulate
from .halftone import Halftone
from .hue import Hue
from .paper import Paper
from .params import ParamFilter
from .regions import Regions
from .saturation import Saturation
from .temporal import Temporal
from .tone import Clamp, Contrast, Gamma, Invert, Levels, Posterize, Ramp

FILTER_CLASSES: tuple[type[ParamFilter], ...] = (
    Hue,
    Saturation,
    Blur,
    Dither,
    Temporal,
    Levels,
    Gamma,
    Contrast,
    Posterize,
    Ramp,
    Invert,
    Clamp,
    Grain,
    Denoise,
    DenoiseTemporal,
    Halftone,
    Paper,
    Granulate,
    DarkenEdges,
    Regions,
)

#: Filtergraph name -> filter class.
REGISTRY: Mapping[str, type[ParamFilter]] = MappingProxyType({c.name: c for c in FILTER_CLASSES})
