"""Filter name -> class."""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

from .blur import Blur
from .denoise import Denoise, DenoiseTemporal
from .dither import Dither
from .grain import Grain
from .hue import Hue
from .params import ParamFilter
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
)

#: Filtergraph name -> filter class.
REGISTRY: Mapping[str, type[ParamFilter]] = MappingProxyType({c.name: c for c in FILTER_CLASSES})
