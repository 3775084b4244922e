"""Objects from a layered PSD (Photoshop, Krita and GIMP write them; psd-tools reads them).

One object per layer with pixels, named by the layer, nearest first (the top layer is the
nearest). A layer's region is where its own alpha AND its layer mask (where the mask is enabled)
AND the masks of the groups around it are above 0.5; the mask outside its stored box is its
background colour. Not part of the region, because they say how the painting shows rather than
where the object is: the layer's opacity and fill, its blend mode, and its effects.

- Hidden layers are skipped, and so is every layer of a hidden group.
- Groups are flattened: each layer inside one is an object of its own; the group's name is not.
- Layers clipped to the layer below (clipping masks: shading painted on a base) belong to that
  base and are skipped; adjustment and fill layers hold no pixels and are skipped.
- Two objects of the same name are an error (rename one), as is a PSD without layers.
- A layer whose mask is a vector mask alone cannot be read (rasterise the mask).
"""

from __future__ import annotations

import os

import numpy as np

from bary_comp.errors import InputError
from bary_comp.proxy.masks import MaskSet, check_masks

_NO_PIXELS = {"adjustment", "solidcolorfill", "gradientfill", "patternfill"}


def _paste(canvas: np.ndarray, values: np.ndarray, left: int, top: int) -> None:
    """Paste ``values`` (H x W) into ``canvas`` at (left, top), cropped to the canvas."""
    h, w = values.shape
    y0, x0 = max(top, 0), max(left, 0)
    y1, x1 = min(top + h, canvas.shape[0]), min(left + w, canvas.shape[1])
    if y1 > y0 and x1 > x0:
        canvas[y0:y1, x0:x1] = values[y0 - top : y1 - top, x0 - left : x1 - left]


def _mask_of(layer, shape: tuple[int, int], path: str) -> np.ndarray | None:
    """The layer's (or group's) raster mask over the canvas, or None when it has none enabled."""
    mask = layer.mask
    if mask is None or mask.disabled:
        if mask is None and layer.has_vector_mask() and layer.kind != "shape":
            raise InputError(
                f"layer {layer.name!r} has a vector mask, which is not read: rasterise its mask", path=path
            )
        return None
    canvas = np.full(shape, mask.background_color / 255.0, np.float32)
    data = layer.numpy("mask")
    if data is not None:
        _paste(canvas, np.asarray(data, np.float32)[:, :, 0], mask.left, mask.top)
    return canvas


def _alpha_of(layer, shape: tuple[int, int]) -> np.ndarray:
    """The layer's own alpha over the canvas (opaque over its box where it stores none)."""
    canvas = np.zeros(shape, np.float32)
    if layer.width <= 0 or layer.height <= 0:
        return canvas
    alpha = layer.numpy("shape")
    values = (
        np.ones((layer.height, layer.width), np.float32) if alpha is None else np.asarray(alpha, np.float32)[:, :, 0]
    )
    _paste(canvas, values, layer.left, layer.top)
    return canvas


def read_psd(path: str) -> MaskSet:
    """The objects of a layered PSD, nearest (top) first."""
    from psd_tools import PSDImage  # a second or so of imports, on this path only

    try:
        psd = PSDImage.open(path)
    except OSError as exc:
        raise InputError(f"cannot read ({exc.strerror or exc})", path=path) from None
    except Exception as exc:  # noqa: BLE001 - psd-tools raises many kinds on a damaged file
        raise InputError(f"not a readable PSD ({type(exc).__name__}: {exc})", path=path) from None
    shape = (psd.height, psd.width)
    if len(psd) == 0:
        raise InputError("the PSD has no layers (it was saved flattened): save it with its layers", path=path)
    names: list[str] = []
    masks: list[np.ndarray] = []

    def walk(group, inherited: np.ndarray | None) -> None:
        for layer in group:  # bottom to top
            if not layer.visible:
                continue
            if layer.is_group():
                own = _mask_of(layer, shape, path)
                walk(layer, own if inherited is None else inherited if own is None else np.minimum(own, inherited))
                continue
            if layer.clipping or layer.kind in _NO_PIXELS:
                continue
            region = _alpha_of(layer, shape)
            own = _mask_of(layer, shape, path)
            for extra in (own, inherited):
                if extra is not None:
                    np.minimum(region, extra, out=region)
            names.append(layer.name)
            masks.append(region)

    walk(psd, None)
    if not names:
        raise InputError("the PSD has no visible layer with pixels", path=path)
    seen: dict[str, int] = {}
    for name in names:
        seen[name] = seen.get(name, 0) + 1
    twice = [n for n, c in seen.items() if c > 1]
    if twice:
        raise InputError(
            f"{len(twice)} layer name(s) are used more than once, e.g. {twice[0]!r} ({seen[twice[0]]} layers): "
            "objects are named by their layers, so rename them",
            path=path,
        )
    names.reverse()
    masks.reverse()
    base = os.path.basename(path)
    check_masks(path, names, masks, [f"{base}, layer {n!r}" for n in names])
    return MaskSet(path, "psd", tuple(names), tuple(masks), ordered=True)
