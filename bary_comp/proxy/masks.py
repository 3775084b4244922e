"""The masks a proxy is built from: a folder of mask images, a layered PSD or a label image.

Every source gives the same thing, a :class:`MaskSet`: one float32 ``H x W`` mask per object
(inside where the value is above 0.5), named, in the source's order (nearest first) when the
source has one, and any per-object settings the source carries.

- A folder: one object per image file, named by the file's stem, read through ``bary_comp.io``
  (OpenImageIO) as stored values, never decoded from sRGB (a mask is data). The mask is the
  image's alpha, unless the image is opaque everywhere, then its grey value (one channel) or the
  mean of R, G and B. A folder has no depth order: ``--order`` gives one where masks overlap.
- A PSD: see ``bary_comp.proxy.psd``.
- A label image with a TOML that names its colours (:func:`read_label_image`).
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bary_comp.errors import BaryCompError, InputError
from bary_comp.io.channels import select_channels
from bary_comp.io.dtype import to_float32
from bary_comp.io.formats import extension_of, is_image_name
from bary_comp.io.probe import read_props
from bary_comp.io.read import read_pixels
from bary_comp.objects import ObjectSettings, settings_of

INSIDE = 0.5  # a pixel is inside its object where its mask is above this
#: Label images: the largest distance (RGB, each channel in [0, 1]) of a pixel from a named colour,
#: or from the line between two named colours (an anti-aliased edge), that still names it.
DEFAULT_LABEL_TOLERANCE = 0.1


@dataclass(frozen=True)
class MaskSet:
    """Named masks of one size, nearest first where ``ordered``."""

    path: str
    kind: str  # "folder", "psd" or "labels"
    names: tuple[str, ...]
    masks: tuple[np.ndarray, ...]  # float32 H x W each
    ordered: bool
    settings: Mapping[str, ObjectSettings] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    @property
    def shape(self) -> tuple[int, int]:
        h, w = self.masks[0].shape
        return h, w

    def without(self, names: set[str]) -> MaskSet:
        keep = [i for i, n in enumerate(self.names) if n not in names]
        return MaskSet(
            self.path,
            self.kind,
            tuple(self.names[i] for i in keep),
            tuple(self.masks[i] for i in keep),
            self.ordered,
            {k: v for k, v in self.settings.items() if k not in names},
            self.notes,
        )


def check_masks(path: str, names: list[str], masks: list[np.ndarray], sources: list[str]) -> None:
    """Every mask of one size and none empty; errors name the object and its file."""
    if not masks:
        raise InputError("no masks found", path=path)
    first = masks[0].shape
    for name, mask, source in zip(names, masks, sources):
        if mask.shape != first:
            raise InputError(
                f"masks of different sizes: {name!r} is {mask.shape[1]}x{mask.shape[0]}, "
                f"{names[0]!r} ({sources[0]}) is {first[1]}x{first[0]}",
                path=source,
            )
        if not np.isfinite(mask).all():
            raise InputError(f"mask {name!r} holds NaN or infinite values", path=source)
        if not (mask > INSIDE).any():
            raise InputError(f"mask {name!r} is empty: no pixel is above {INSIDE}", path=source)


def mask_of_pixels(pixels: np.ndarray) -> np.ndarray:
    """One mask from an image's channels (``H x W x C``, C = 1, 2, 3 or 4): the alpha (last
    channel of 2 or 4) unless it is opaque everywhere, else grey or the mean of R, G, B."""
    pixels = to_float32(pixels)
    channels = pixels.shape[2]
    if channels in (2, 4):
        alpha = pixels[:, :, -1]
        if not (alpha > INSIDE).all():
            return np.ascontiguousarray(alpha, np.float32)
        pixels = pixels[:, :, :-1]
    return np.ascontiguousarray(pixels.mean(axis=2, dtype=np.float32))


def read_mask_image(path: str) -> np.ndarray:
    """The mask of one image file (its display window)."""
    props = read_props(path)
    selection = select_channels(props, None, label="mask")
    return mask_of_pixels(read_pixels(path, selection, props.parts[selection.part]))


def read_mask_folder(folder: str) -> MaskSet:
    """One object per image file of ``folder``, named by the file's stem, sorted by name."""
    try:
        entries = sorted(os.listdir(folder))
    except OSError as exc:
        raise InputError(f"cannot list the folder ({exc.strerror or exc})", path=folder) from None
    files = [e for e in entries if not e.startswith(".") and is_image_name(e)]
    if not files:
        raise InputError("the folder holds no mask images", path=folder)
    stems: dict[str, str] = {}
    for name in files:
        stem = os.path.splitext(name)[0]
        if stem in stems:
            raise InputError(f"two masks name the object {stem!r}: {stems[stem]} and {name}", path=folder)
        stems[stem] = name
    paths = [os.path.join(folder, stems[s]) for s in stems]
    masks = [read_mask_image(p) for p in paths]
    check_masks(folder, list(stems), masks, paths)
    return MaskSet(folder, "folder", tuple(stems), tuple(masks), ordered=False)


def _colour(value: Any, where: str) -> np.ndarray:
    """A TOML colour: ``"#rrggbb"`` or ``[r, g, b]`` 8-bit codes, as [0, 1] values."""
    if isinstance(value, str):
        text = value.strip().lstrip("#")
        if len(text) == 6:
            try:
                return np.array([int(text[i : i + 2], 16) for i in (0, 2, 4)], np.float64) / 255.0
            except ValueError:
                pass
    elif isinstance(value, list) and len(value) == 3 and all(isinstance(v, int) and 0 <= v <= 255 for v in value):
        return np.array(value, np.float64) / 255.0
    raise InputError(f"{where}: a colour is '#rrggbb' or [r, g, b] with 8-bit codes (0-255), not {value!r}")


def _segment_distance(colours: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each colour (``N x 3``) from the segment between ``a`` and ``b``."""
    ab = b - a
    t = np.clip(((colours - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.linalg.norm(colours - (a + t[:, None] * ab), axis=1)


def label_masks(pixels: np.ndarray, colours: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Label of each pixel (index into ``colours``; -1 where no colour names it) and the
    distinct unnamed colours. A pixel takes its nearest named colour when it lies within
    ``tolerance`` of that colour or of the line between two named colours (an anti-aliased mix)."""
    flat = pixels.reshape(-1, pixels.shape[-1])[:, :3].astype(np.float64)
    unique, inverse = np.unique(flat, axis=0, return_inverse=True)
    distance = np.linalg.norm(unique[:, None, :] - colours[None, :, :], axis=2)
    nearest = distance.argmin(axis=1)
    named = distance.min(axis=1) <= tolerance
    for i in range(len(colours)):
        for j in range(i + 1, len(colours)):
            rest = ~named
            if not rest.any():
                break
            named[rest] |= _segment_distance(unique[rest], colours[i], colours[j]) <= tolerance
    labels = np.where(named, nearest, -1)[inverse.ravel()].reshape(pixels.shape[:2])
    return labels, unique[~named]


def read_label_image(path: str, labels_path: str) -> MaskSet:
    """Objects from a label image and the TOML that names its colours::

    tolerance = 0.1            # optional (RGB distance, channels in [0, 1])
    order = ["boat", "pond"]   # optional: nearest first (default: the order of [colours])
    [colours]
    boat = "#c04020"
    pond = [40, 90, 160]
    [objects.pond]             # optional: the --object keys
    shape = "ground"
    """
    try:
        with open(labels_path, "rb") as handle:
            table = tomllib.load(handle)
    except OSError as exc:
        raise InputError(f"cannot read the labels ({exc.strerror or exc})", path=labels_path) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", path=labels_path) from None
    where = labels_path
    unknown = sorted(set(table) - {"tolerance", "order", "colours", "colors", "objects"})
    if unknown:
        raise InputError(f"unknown key {unknown[0]!r}; the keys are tolerance, order, colours, objects", path=where)
    named = table.get("colours", table.get("colors"))
    if not isinstance(named, dict) or not named:
        raise InputError("a [colours] table naming each label colour is needed", path=where)
    tolerance = table.get("tolerance", DEFAULT_LABEL_TOLERANCE)
    if isinstance(tolerance, bool) or not isinstance(tolerance, int | float) or not 0 <= tolerance < 1:
        raise InputError(f"tolerance must be a number in [0, 1), not {tolerance!r}", path=where)
    names = list(named)
    colours = np.stack([_colour(named[n], f"{where}: colour of {n!r}") for n in names])
    objects = table.get("objects", {})
    if not isinstance(objects, dict):
        raise InputError("[objects] must be a table of tables", path=where)
    settings: dict[str, ObjectSettings] = {}
    for name, values in objects.items():
        if name not in named:
            raise InputError(f"[objects.{name}] names no colour of [colours]", path=where)
        if not isinstance(values, dict):
            raise InputError(f"[objects.{name}] must be a table", path=where)
        try:
            settings[name] = settings_of(values, f"{where}: [objects.{name}]")
        except BaryCompError as exc:
            raise InputError(exc.message) from None
    order = table.get("order", names)
    if not isinstance(order, list) or sorted(order) != sorted(names):
        raise InputError("order must list every colour's name once, nearest first", path=where)

    props = read_props(path)
    selection = select_channels(props, None, label="labels")
    pixels = to_float32(read_pixels(path, selection, props.parts[selection.part]))
    if len(selection.colour) == 1:
        pixels = np.repeat(pixels[:, :, :1], 3, axis=2)
    labels, unnamed = label_masks(pixels, colours, float(tolerance))
    if len(unnamed):
        count = int((labels < 0).sum())
        ys, xs = np.nonzero(labels < 0)
        codes = np.round(unnamed[0] * 255).astype(int)
        raise InputError(
            f"{len(unnamed)} colour(s) have no name, e.g. #{codes[0]:02x}{codes[1]:02x}{codes[2]:02x} "
            f"({count} pixels, the first at x={xs[0]}, y={ys[0]}): no named colour, nor a mix of two, lies within "
            f"the tolerance {tolerance:g}; name it in {os.path.basename(labels_path)}'s [colours]",
            path=path,
        )
    masks = {n: (labels == i).astype(np.float32) for i, n in enumerate(names)}
    for n in names:
        if not masks[n].any():
            raise InputError(f"the label colour of {n!r} ({named[n]!r}) covers no pixel", path=path)
    return MaskSet(
        path,
        "labels",
        tuple(order),
        tuple(masks[n] for n in order),
        ordered=True,
        settings=settings,
    )


def is_psd(path: str) -> bool:
    return extension_of(path) in (".psd", ".psb")
