"""Inputs for the several-light and ramp renders, written with OpenImageIO directly, and the
composites they should give computed in float64 numpy from the stored values (never through
bary-comp)."""

from __future__ import annotations

import numpy as np

from bary_comp.pipeline.inputs import Light
from tests.exrfiles import stored, write_exr

SIZE = (12, 16)  # rows, columns
FRAMES = (1, 2, 3, 4)


def write_inputs(root, names, *, seed=11, weight_channels=None, frames=FRAMES, size=SIZE):
    """Float EXR sequences: the base ``T0/``, and per name a painting ``T1_<name>/`` and a
    weight ``W_<name>/`` (three channels, or ``weight_channels[name]``) with values beyond
    [0, 1], so that clamps and policies show. Returns the base's folder and the lights."""
    rng = np.random.default_rng(seed)
    weight_channels = weight_channels or {}

    def sequence(folder, channels, low, high):
        for f in frames:
            pixels = rng.uniform(low, high, size=(*size, channels)).astype(np.float32)
            write_exr(root / folder / f"x.{f:04d}.exr", pixels, pixel_type="float")
        return str(root / folder)

    base = sequence("T0", 3, 0.0, 2.0)
    lights = [
        Light(name, sequence(f"T1_{name}", 3, 0.0, 2.0), sequence(f"W_{name}", weight_channels.get(name, 3), -0.3, 1.3))
        for name in names
    ]
    return base, lights


def values(folder, frame):
    """The stored values of one frame of a sequence written by :func:`write_inputs`."""
    return stored(f"{folder}/x.{frame:04d}.exr")


def lights_reference(base, paintings, weights, policy):
    """C = T0 + sum_i W_i (T1_i - T0), each W_i clamped to [0, 1] (not under ``free``) and,
    under ``normalize``, every channel's weights divided by their sum where it exceeds 1."""
    weights = [np.broadcast_to(w, base.shape) for w in weights]
    if policy != "free":
        weights = [np.clip(w, 0.0, 1.0) for w in weights]
    if policy == "normalize":
        total = sum(weights)
        scale = np.where(total > 1.0, 1.0 / np.maximum(total, 1e-300), 1.0)
        weights = [w * scale for w in weights]
    return base + sum(w * (p - base) for w, p in zip(weights, paintings))


def hat(w, knots, k):
    """The piecewise-linear hat of knot ``k``: 1 at its knot, 0 at its neighbours' and beyond."""
    w = np.asarray(w, np.float64)
    out = np.zeros_like(w)
    if k > 0:
        lo, at = knots[k - 1], knots[k]
        rising = (w >= lo) & (w <= at)
        out[rising] = (w[rising] - lo) / (at - lo)
    else:
        out[w <= knots[0]] = 1.0
    if k < len(knots) - 1:
        at, hi = knots[k], knots[k + 1]
        falling = (w >= at) & (w <= hi)
        out[falling] = (hi - w[falling]) / (hi - at)
    else:
        out[w >= knots[-1]] = 1.0
    return out


def ramp_reference(paintings, w, knots):
    """C = sum_k B_k(W) P_k with the hats at ``knots``, W clamped to [0, 1]."""
    w = np.broadcast_to(np.clip(w, 0.0, 1.0), paintings[0].shape)
    return sum(hat(w, knots, k) * p for k, p in enumerate(paintings))


def policy_weights(w):
    """The W policy of blend_weights, written out: NaN as 0, +Inf as 1, -Inf as 0."""
    w = np.asarray(w, np.float64).copy()
    w[np.isnan(w)] = 0.0
    w[np.isposinf(w)] = 1.0
    w[np.isneginf(w)] = 0.0
    return w
