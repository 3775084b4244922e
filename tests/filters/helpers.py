"""Helpers of the filter tests: example settings of every filter, small test images."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp import filters as F

H, W = 48, 64

#: One representative, non-identity setting per filter (used by the laws run on every filter).
EXAMPLES = {
    "hue": [F.Hue(shift_deg=45.0), F.Hue(shift_deg=-80.0, space="hsv")],
    "saturation": [F.Saturation(factor=1.7), F.Saturation(factor=0.3, space="hsv")],
    "blur": [
        F.Blur(sigma_px=2.0),
        F.Blur(sigma_px=12.0),
        F.Blur(sigma_px=2.0, kind="box"),
        F.Blur(sigma_px=1.0, kind="median"),
        F.Blur(sigma_px=4.0, kind="median"),
        F.Blur(sigma_px=2.0, kind="bilateral"),
        F.Blur(sigma_px=3.0, kind="guided"),
    ],
    "dither": [
        F.Dither(),
        F.Dither(method="floyd-steinberg", levels=3),
        F.Dither(method="atkinson"),
        F.Dither(method="blue-noise", dot_px=3),
        F.Dither(method="random", mode="luma", seed=7),
    ],
    "temporal": [F.Temporal(), F.Temporal(kind="median", motion="flow")],
    "levels": [F.Levels(in_black=0.1, in_white=0.8, gamma=1.4, out_black=0.05, out_white=0.9)],
    "gamma": [F.Gamma(gamma=2.2)],
    "contrast": [F.Contrast(factor=1.8, pivot=0.4)],
    "posterize": [F.Posterize(bands=5, softness=0.2), F.Posterize()],
    "ramp": [F.Ramp(stops=(0.0, 0.3, 0.7, 1.0), values=(0.0, 0.1, 0.9, 1.0))],
    "invert": [F.Invert()],
    "clamp": [F.Clamp(lo=0.2, hi=0.7)],
    "grain": [
        F.Grain(strength=0.5, scale_px=2.0, seed=3),
        F.Grain(motion="fixed"),
        F.Grain(motion="boil", boil_frames=2),
    ],
    "denoise": [
        F.Denoise(),
        F.Denoise(quality="fast", strength=0.5),
        F.Denoise(method="bilateral", guide="w", strength=2.0),
        F.Denoise(method="guided", guide="w", edge_value=0.2, radius_px=5),
        F.Denoise(method="bilateral", guide="w"),
        F.Denoise(method="nlmeans"),
        F.Denoise(method="tv", strength=2.0),
        F.Denoise(method="wavelet", noise_value=0.05),
    ],
    "denoise_temporal": [F.DenoiseTemporal(), F.DenoiseTemporal(motion="none", noise_value=0.05)],
    "halftone": [
        F.Halftone(),
        F.Halftone(shape="square", dots_per_100px=20.0, angles_deg=(45.0,), mode="luma", seed=4),
        F.Halftone(shape="line", motion="flow", anchor_frames=3),
        F.Halftone(motion="boil", boil_frames=2),
    ],
    "paper": [F.Paper(), F.Paper(strength=0.8, scale_px=1.0, fibres=0.0, seed=5, motion="boil")],
    "granulate": [F.Granulate(), F.Granulate(strength=1.0, scale_px=4.0, seed=2, motion="boil", boil_frames=3)],
    "darken_edges": [F.DarkenEdges(), F.DarkenEdges(strength=1.0, width_px=6.0)],
    "regions": [
        F.Regions(guide="w", regions=30),
        F.Regions(method="felzenszwalb", guide="w", regions=20, amount=0.5),
    ],
}

#: Settings documented as the identity of each filter.
IDENTITIES = {
    "hue": [F.Hue(shift_deg=0.0), F.Hue(shift_deg=360.0), F.Hue(shift_deg=-720.0, space="hsv")],
    "saturation": [F.Saturation(factor=1.0), F.Saturation(factor=1.0, space="hsv")],
    "blur": [F.Blur(sigma_px=0.0, kind=k) for k in ("gaussian", "box", "median", "bilateral", "guided")],
    "temporal": [F.Temporal(radius_frames=0), F.Temporal(radius_frames=0, motion="flow")],
    "levels": [F.Levels()],
    "gamma": [F.Gamma(gamma=1.0)],
    "contrast": [F.Contrast(factor=1.0, pivot=0.3)],
    "posterize": [F.Posterize(bands=3, softness=1.0)],
    "ramp": [F.Ramp()],
    "clamp": [F.Clamp(lo=-10.0, hi=10.0)],
    "grain": [F.Grain(strength=0.0, seed=9)],
    "denoise": [F.Denoise(strength=0.0, method=m) for m in ("oidn", "guided", "bilateral", "nlmeans", "tv", "wavelet")],
    "denoise_temporal": [F.DenoiseTemporal(strength=0.0), F.DenoiseTemporal(radius_frames=0)],
    "paper": [F.Paper(strength=0.0), F.Paper(strength=0.0, motion="flow")],
    "granulate": [F.Granulate(strength=0.0, motion="boil")],
    "darken_edges": [F.DarkenEdges(strength=0.0, width_px=8.0)],
    "regions": [F.Regions(amount=0.0)],
    # dither and halftone have no exact identity; invert's identity (twice) is tested in
    # test_filters_tone.
}

POINTWISE = {
    "hue",
    "saturation",
    "levels",
    "gamma",
    "contrast",
    "posterize",
    "ramp",
    "invert",
    "clamp",
    "grain",
    "paper",
    "granulate",
}


def smooth(rng: np.random.Generator, h: int = H, w: int = W, c: int = 3, sigma: float = 3.0) -> np.ndarray:
    """A smooth random image in about [0.05, 0.95], float32."""
    import cv2

    x = rng.random((h, w, c), dtype=np.float32)
    x = cv2.GaussianBlur(x, (0, 0), sigma, borderType=cv2.BORDER_REFLECT).reshape(h, w, c)
    x = (x - x.min()) / (x.max() - x.min() + 1e-12)
    return (0.05 + 0.9 * x).astype(np.float32)


def box_mean(x: np.ndarray, k: int) -> np.ndarray:
    import cv2

    return cv2.blur(x.astype(np.float32), (k, k), borderType=cv2.BORDER_REFLECT).reshape(x.shape)


def all_examples():
    for name, items in EXAMPLES.items():
        for f in items:
            yield pytest.param(f, id=f"{name}:{f}")


def all_identities():
    for name, items in IDENTITIES.items():
        for f in items:
            yield pytest.param(f, id=f"{name}:{f}")
