"""Named chains: the paper's four W manipulations, and looks of a painting medium."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from .blur import Blur
from .chain import Chain
from .dither import Dither
from .edges import DarkenEdges
from .errors import FilterError
from .granulate import Granulate
from .hue import Hue
from .paper import Paper
from .regions import Regions
from .saturation import Saturation
from .tone import Posterize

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
        # Ink on rice paper: grey ink in a few soft tones, dark rims where a stroke ends, and a
        # fibrous paper that the ink soaks into.
        "ink": Chain(
            [
                Saturation(factor=0.0),
                Posterize(bands=4, softness=0.4),
                DarkenEdges(strength=0.6, width_px=1.5),
                Paper(strength=0.12, scale_px=1.5, fibres=0.9),
            ]
        ),
        # Watercolour: flat washes over T1's strokes, soft edges with darkened rims, pigment
        # granulation and a cloudy cold-press paper.
        "watercolour": Chain(
            [
                Regions(regions=600, amount=0.85),
                Blur(sigma_px=2.0),
                DarkenEdges(strength=0.35, width_px=3.0),
                Granulate(strength=0.1, scale_px=2.5),
                Paper(strength=0.08, scale_px=3.0, fibres=0.3),
            ]
        ),
    }
)

PRESET_DOCS: Mapping[str, str] = MappingProxyType(
    {
        "greenish": "hue shift toward green",
        "vivid": "hue shift and saturation up",
        "soft": "a strong blur of W",
        "pointillist": "coloured dither with large dots",
        "ink": "ink on rice paper: grey tones, dark rims, fibrous paper",
        "watercolour": "washes over T1's strokes, dark rims, granulation, paper",
    }
)


def preset(name: str) -> Chain:
    """The chain of preset ``name``."""
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise FilterError(f"unknown preset {name!r}; presets: {', '.join(PRESETS)}") from None
