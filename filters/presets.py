"""Named chains reproducing the paper's four W manipulations."""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

from .blur import Blur
from .chain import Chain
from .dither import Dither
from .errors import FilterError
from .hue import Hue
from .saturation import Saturation

#: Preset name -> chain. Names are usable as filter names inside a filtergraph.
PRESETS: Mapping[str, Chain] = MappingProxyType(
    {
        # Hue shift toward green: +60 deg in OkLCh turns warm parts of W green and, on the lily
        # sample, maximises the green of the composite (G / (R + B) up 17%).
        "greenish": Chain([Hue(shift_deg=60.0)]),
        # A small hue shift with a strong chroma boost.
        "vivid": Chain([Hue(shift_deg=20.0), Saturation(factor=1.8)]),
        # A strong (linear-light) Gaussian blur of W.
        "soft": Chain([Blur(sigma_px=12.0)]),
        # Large coloured dots: per-channel blue-noise dither in 4 px cells.
        "pointillist": Chain([Saturation(factor=1.3), Dither(method="blue-noise", levels=2, dot_px=4)]),
    }
)

PRESET_DOCS: Mapping[str, str] = MappingProxyType(
    {
        "greenish": "hue shift toward green",
        "vivid": "hue shift and saturation up",
        "soft": "a strong blur of W",
        "pointillist": "coloured dither with large dots",
    }
)


def preset(name: str) -> Chain:
    """The chain of preset ``name``."""
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise FilterError(f"unknown preset {name!r}; presets: {', '.join(PRESETS)}") from None
