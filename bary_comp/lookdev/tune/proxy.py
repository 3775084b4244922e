"""Proxy renders: the chain run on inputs downscaled to the preview width, for instant feedback.

An exact preview computes the frame at full resolution and only then downscales it; on a 1080p
frame a colour filter alone takes a few hundred milliseconds on a loaded two-core machine. A
proxy, as in a compositor's proxy mode, downscales each decoded input once per frame (cached),
runs the chain with its pixel sizes scaled by the same factor (``blur=sigma_px=4`` at half width
runs as ``sigma_px=2``) and blends at the preview size. It is an approximation (a filter of an
average is not the average of a filter), so the page shows it first and replaces it with the
exact view of the same frame; playback shows proxies.

A chain has no proxy when a pixel size would leave its range (a one-pixel dither dot has no
half-pixel version): the page then shows the exact view only.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from bary_comp import filters
from bary_comp.filters.oklab_plane import fuse_oklab_plane
from bary_comp.filters.params import params_of

#: The unit that marks a parameter as a size in pixels (``sigma_px``, ``dot_px``, ``scale_px``).
PIXEL_UNIT = "px"


def proxy_chain(chain, scale: float):
    """``chain`` with every pixel size multiplied by ``scale`` and adjacent Oklab-plane filters
    fused (``hue,saturation`` in one pass: the same values but for float32 rounding), or None
    when a pixel size would leave its parameter's range (the chain then has no faithful proxy)."""
    scaled = []
    for f in chain:
        changes = {}
        for p in params_of(type(f)):
            if p.unit != PIXEL_UNIT or p.type not in ("float", "int"):
                continue
            value = getattr(f, p.name) * scale
            if p.type == "int":
                value = int(round(value))
            lo, hi = p.range or (-math.inf, math.inf)
            if not lo <= value <= hi:
                return None
            changes[p.name] = value
        try:
            scaled.append(dataclasses.replace(f, **changes) if changes else f)
        except filters.FilterError:
            return None
    return fuse_oklab_plane(filters.Chain(scaled))


class ProxyLoader:
    """An input loader whose frames are ``width`` x ``height`` (area-averaged colour of the
    decoded frame; values stay within the range they had, so ``bounded`` still holds)."""

    def __init__(self, loader, width: int, height: int):
        self._loader = loader
        self.plan = loader.plan
        self.size = (int(width), int(height))

    def load(self, frame: int):
        import cv2

        layer = self._loader.load(frame)
        colour = np.ascontiguousarray(layer.colour)  # the tuner's loaders read no alpha
        small = cv2.resize(colour, self.size, interpolation=cv2.INTER_AREA)
        small = small.reshape(self.size[1], self.size[0], colour.shape[2])
        return dataclasses.replace(layer, pixels=small, shared=True)


__all__ = ["PIXEL_UNIT", "ProxyLoader", "proxy_chain"]
