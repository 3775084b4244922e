"""The render's albedo and normal passes that ``denoise=method=oidn`` reads beside W.

A pass is named by ``albedo=PATH`` / ``normal=PATH``: a still, a sequence (``DIR/``,
``albedo.####.exr``, ``%04d``) read at the frame being filtered, or a multilayer file holding the
pass as a layer, such as W's own render. In a file with layers the pass is the first layer
found of (ignoring a view-layer prefix and case):

- albedo: ``Denoising Albedo`` (Blender's Cycles), ``denoise_albedo`` (Arnold), ``albedo``
  (RenderMan, and most others), ``diffuse_albedo`` (older Arnold), ``DiffCol`` (Cycles' diffuse
  colour pass);
- normal: ``Denoising Normal`` (Cycles), ``N`` (Arnold), ``normal`` (RenderMan), ``Normal``
  (Cycles' normal pass);

and in a file without layers its own colour (R, G, B, or X, Y, Z; a grey pass counts for all
three). A file with layers but none of these names is an error that lists its layers.
Passes are scene-linear float data (EXR): values are taken as stored, albedo clipped to [0, 1]
and normals to [-1, 1] as OIDN wants them (world or camera space, OIDN takes either), NaN and
Inf as 0. A file that does not exist for a frame, holds no float channels or is not W's size
is an error naming the file and the frame.
"""

from __future__ import annotations

import os
from functools import lru_cache

import numpy as np

from bary_comp.errors import BaryCompError, InputError
from bary_comp.io.channels import Selection, layers_of, select_channels
from bary_comp.io.probe import ImageProps, read_props
from bary_comp.io.read import RowReader
from bary_comp.io.sequence import Source, resolve_source

from .errors import FilterError

#: Layer names of each pass, in the order they are looked for (compared without case).
LAYER_NAMES = {
    "albedo": ("denoising albedo", "denoise_albedo", "albedo", "diffuse_albedo", "diffcol"),
    "normal": ("denoising normal", "n", "normal"),
}
#: The range OIDN takes each pass in.
RANGES = {"albedo": (0.0, 1.0), "normal": (-1.0, 1.0)}
_FLOAT_TYPES = {"half", "float"}


@lru_cache(maxsize=8)
def source_of(kind: str, spec: str) -> Source:
    """Where the frames of a pass come from (a directory is listed once per process)."""
    try:
        source = resolve_source(kind, spec)
    except BaryCompError as exc:
        raise FilterError(f"denoise: {kind}={spec}: {exc.message}") from None
    if source.is_video:
        raise FilterError(f"denoise: {kind}={spec}: a video cannot hold a {kind} pass; give EXR frames")
    return source


def pass_layer(props: ImageProps, kind: str) -> str | None:
    """The layer of ``props`` that holds the ``kind`` pass, None for the file's own colour."""
    wanted = LAYER_NAMES[kind]
    found: dict[str, str] = {}
    for name in layers_of(props):
        short = name.rsplit(".", 1)[-1].lower() if "." in name else name.lower()
        found.setdefault(short, name)
        found.setdefault(name.lower(), name)
    for candidate in wanted:
        if candidate in found:
            return found[candidate]
    if found:
        raise InputError(
            f"denoise: no {kind} pass among the layers {', '.join(layers_of(props))}; a {kind} pass is a "
            f"layer named {', '.join(repr(n) for n in wanted)} (any case, after a view layer), or a file of its own",
            path=props.path,
        )
    return None


@lru_cache(maxsize=32)
def _selection(path: str, kind: str, mtime_key: float) -> tuple[ImageProps, Selection]:
    props = read_props(path)
    selection = select_channels(props, pass_layer(props, kind), label=kind)
    part = props.parts[selection.part]
    types = {part.channel_types[i] if i < len(part.channel_types) else part.channel_types[0] for i in selection.colour}
    if not types <= _FLOAT_TYPES:
        raise InputError(
            f"denoise: {kind} pass {', '.join(selection.names)} is stored as {', '.join(sorted(types))}; "
            f"a {kind} pass must be float data (write it as EXR)",
            path=path,
        )
    return props, selection


def selection_for(path: str, kind: str) -> tuple[ImageProps, Selection]:
    """The header of one pass file and the channels that hold the pass."""
    try:
        stamp = os.stat(path).st_mtime
    except OSError as exc:
        raise InputError(f"denoise: the {kind} pass cannot be read ({exc.strerror or exc})", path=path) from None
    return _selection(path, kind, stamp)


def check_pass(kind: str, spec: str, width: int, height: int) -> None:
    """Before frame one: the pass's first file resolves, holds float channels and is W's size."""
    source = source_of(kind, spec)
    first = source.path(source.frames[0]) if source.frames else source.path(0)
    try:
        props, selection = selection_for(first, kind)
    except BaryCompError as exc:
        raise FilterError(f"denoise: {kind}={spec}: {exc}") from None
    w, h = props.parts[selection.part].display_window[2:]
    if (w, h) != (width, height):
        raise FilterError(
            f"denoise: {kind}={spec}: {first} is {w} x {h} px, W is {width} x {height} px; "
            f"the {kind} pass must be rendered at W's size"
        )


def read_pass(kind: str, spec: str, frame: int, row0: int, rows: int, width: int, height: int) -> np.ndarray:
    """Rows ``[row0, row0 + rows)`` of the ``kind`` pass of ``frame``, float32 ``rows x width x 3``
    in OIDN's range. ``width`` and ``height``: W's frame. A pass larger than W by the same factor
    on both sides (the tuner's downscaled proxies) is resized to it."""
    import cv2

    source = source_of(kind, spec)
    path = source.path(frame)
    try:
        props, selection = selection_for(path, kind)
        fw, fh = props.parts[selection.part].display_window[2:]
        part = props.parts[selection.part]
        if (fw, fh) == (width, height):
            reader = RowReader(path, selection, part)
            try:
                got = reader.rows(row0, row0 + rows)
            finally:
                reader.close()
        elif abs(fw * height - fh * width) <= 0.01 * fw * height and fw > width:
            reader = RowReader(path, selection, part)
            try:
                whole = reader.rows(0, fh)
            finally:
                reader.close()
            small = cv2.resize(
                np.ascontiguousarray(whole, dtype=np.float32), (width, height), interpolation=cv2.INTER_AREA
            )
            got = (small[:, :, None] if small.ndim == 2 else small)[row0 : row0 + rows]
        else:
            raise InputError(f"denoise: the {kind} pass is {fw} x {fh} px, W is {width} x {height} px", path=path)
    except BaryCompError as exc:
        if exc.frame is None:
            exc.frame = frame
        raise
    got = np.asarray(got, dtype=np.float32)
    if got.shape[2] == 1:
        got = np.repeat(got, 3, axis=2)
    lo, hi = RANGES[kind]
    return np.clip(np.nan_to_num(got, nan=0.0, posinf=0.0, neginf=0.0), lo, hi).astype(np.float32, copy=False)
