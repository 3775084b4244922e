"""Subtle motion of proxy objects as looping keyframes (``motion=sway|bob|ripple``).

- ``sway``: a rotation about the object's base, about the axis through it towards the camera
  (world Z), so its top moves ``amplitude_px`` pixels either way: ``angle = amplitude_px / height``
  with the object's height in pixels.
- ``bob``: an up-and-down translation of ``amplitude_px`` pixels (metres at the object's depth).
- ``ripple``: waves of the surface's normals, which need the renderer: left to the scene stage,
  which reads the extras.

Each is one sine period of ``period_frames`` frames at the proxy's fps, sampled ``KEYS_PER_PERIOD``
times, linear between keys, first key equal to the last so it loops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bary_comp.objects import Motion
from bary_comp.proxy.model import Proxy, ProxyObject

DEFAULT_AMPLITUDE_PX = 3.0
DEFAULT_PERIOD_FRAMES = 48.0
KEYS_PER_PERIOD = 24


@dataclass(frozen=True)
class Track:
    """One node's keys: ``path`` is glTF's ``rotation`` (x, y, z, w quaternions) or ``translation``."""

    node: str
    path: str
    times_s: np.ndarray  # K float32
    values: np.ndarray  # K x 4 or K x 3 float32


def _phase(obj: ProxyObject, fps: float) -> tuple[np.ndarray, np.ndarray, float]:
    period = obj.settings.period_frames or DEFAULT_PERIOD_FRAMES
    times = np.arange(KEYS_PER_PERIOD + 1) * (period / fps / KEYS_PER_PERIOD)
    wave = np.sin(2 * math.pi * np.arange(KEYS_PER_PERIOD + 1) / KEYS_PER_PERIOD)
    return times.astype(np.float32), wave, obj.settings.amplitude_px or DEFAULT_AMPLITUDE_PX


def track_of(obj: ProxyObject, proxy: Proxy) -> Track | None:
    """The keys of one object's motion, or None (no motion, or one that needs the renderer)."""
    motion = obj.settings.motion
    if motion in (None, Motion.NONE, Motion.RIPPLE):
        return None
    times, wave, amplitude_px = _phase(obj, proxy.fps)
    if motion == Motion.SWAY:
        height_px = float(np.ptp(obj.image_points[:, 1]))
        half = 0.5 * (amplitude_px / max(height_px, 1.0)) * wave
        values = np.column_stack([np.zeros_like(half), np.zeros_like(half), np.sin(half), np.cos(half)])
        return Track(obj.name, "rotation", times, values.astype(np.float32))
    depth = proxy.camera.project(obj.origin[None, :])[2][0]
    metres = amplitude_px * (proxy.camera.pixel_m if proxy.camera.orthographic else depth / proxy.camera.focal_px)
    values = obj.origin[None, :] + np.outer(metres * wave, [0.0, 1.0, 0.0])
    return Track(obj.name, "translation", times, values.astype(np.float32))


def tracks(proxy: Proxy) -> list[Track]:
    return [t for o in proxy.objects if (t := track_of(o, proxy)) is not None]
