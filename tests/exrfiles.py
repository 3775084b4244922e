"""EXR files in the layouts renderers write, made with OpenImageIO's ImageOutput directly, and
their stored values read back with OpenImageIO directly (never through bary-comp)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parent / "data"


def write_exr(
    path,
    pixels: np.ndarray,
    *,
    channels=None,
    pixel_type="half",
    compression="zip",
    tile=None,
    mip=False,
    line_order=None,
    origin=(0, 0),
    display=None,
    attrs=(),
    channel_types=None,
) -> Path:
    """One part: ``pixels`` is the data window (``H x W x C``) at ``origin``; ``display`` is the
    display window ``(x, y, w, h)`` (default: the data window); ``tile`` ``(w, h)`` writes tiles,
    ``mip`` every MIP level down to 1x1, each filled with 7.0 so that reading any level but 0
    shows; ``channel_types`` gives each channel its own type (``half``, ``float``)."""
    import OpenImageIO as oiio

    pixels = np.asarray(pixels)
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    h, w, c = pixels.shape
    spec = oiio.ImageSpec(w, h, c, oiio.TypeDesc(pixel_type))
    spec.channelnames = tuple(channels) if channels else (("Y",) if c == 1 else ("R", "G", "B", "A")[:c])
    if channel_types:
        spec.channelformats = tuple(oiio.TypeDesc(t) for t in channel_types)
    spec.x, spec.y = origin
    spec.full_x, spec.full_y, spec.full_width, spec.full_height = display or (*origin, w, h)
    spec.attribute("compression", compression)
    if line_order:
        spec.attribute("openexr:lineOrder", line_order)
    if tile:
        spec.tile_width, spec.tile_height = tile
    if mip:
        spec.attribute("textureformat", "Plain Texture")  # OIIO's EXR writer makes MIP levels then
    for name, value in attrs:
        spec.attribute(name, value)
    os.makedirs(os.path.dirname(str(path)) or ".", exist_ok=True)
    out = oiio.ImageOutput.create(str(path))
    assert out is not None and out.open(str(path), spec), oiio.geterror()
    assert out.write_image(np.ascontiguousarray(pixels)), out.geterror()
    lw, lh = w, h
    while mip and (lw, lh) != (1, 1):
        lw, lh = max(1, lw // 2), max(1, lh // 2)
        small = oiio.ImageSpec(spec)
        small.width, small.height, small.full_width, small.full_height = lw, lh, lw, lh
        assert out.open(str(path), small, "AppendMIPLevel"), out.geterror()
        assert out.write_image(np.full((lh, lw, c), 7.0, np.float32)), out.geterror()
    assert out.close(), out.geterror()
    return Path(path)


def write_parts(path, parts) -> Path:
    """A multi-part EXR: ``parts`` is a list of ``(name, pixels, channel names)``, half, ZIP."""
    import OpenImageIO as oiio

    specs = []
    for name, pixels, channels in parts:
        h, w, c = pixels.shape
        spec = oiio.ImageSpec(w, h, c, oiio.HALF)
        spec.channelnames = tuple(channels)
        spec.attribute("name", name)
        spec.attribute("compression", "zip")
        specs.append(spec)
    os.makedirs(os.path.dirname(str(path)) or ".", exist_ok=True)
    out = oiio.ImageOutput.create(str(path))
    assert out is not None and out.open(str(path), specs), oiio.geterror()
    for index, (spec, (_, pixels, _)) in enumerate(zip(specs, parts)):
        if index:
            assert out.open(str(path), spec, "AppendSubimage"), out.geterror()
        assert out.write_image(np.ascontiguousarray(pixels)), out.geterror()
    assert out.close(), out.geterror()
    return Path(path)


def header(path, part: int = 0):
    """The ImageSpec of ``part`` (level 0)."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    assert inp is not None, oiio.geterror()
    assert inp.seek_subimage(part, 0)
    spec = inp.spec()
    inp.close()
    return spec


def stored(path, channels=None, part: int = 0) -> np.ndarray:
    """The stored values of ``channels`` (names; default all) of level 0 of ``part``, float64
    (unsigned ints as integers), over the display window: each data-window pixel at its absolute position, 0 elsewhere."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    assert inp is not None, oiio.geterror()
    assert inp.seek_subimage(part, 0)
    spec = inp.spec()
    types = {str(t) for t in spec.channelformats} or {str(spec.format)}
    # Unsigned-int channels (IDs) as their integers; OIIO would normalise them to [0, 1] as float.
    data = inp.read_image(part, 0, 0, spec.nchannels, oiio.UINT32 if types == {"uint"} else oiio.FLOAT)
    assert data is not None, inp.geterror()
    inp.close()
    data = np.asarray(data, np.float64).reshape(spec.height, spec.width, spec.nchannels)
    names = list(spec.channelnames)
    if channels is not None:
        data = data[:, :, [names.index(c) for c in channels]]
    out = np.zeros((spec.full_height, spec.full_width, data.shape[2]))
    ys, xs = spec.y + np.arange(spec.height), spec.x + np.arange(spec.width)  # absolute coordinates
    rows = (ys >= spec.full_y) & (ys < spec.full_y + spec.full_height)
    cols = (xs >= spec.full_x) & (xs < spec.full_x + spec.full_width)
    out[np.ix_(ys[rows] - spec.full_y, xs[cols] - spec.full_x)] = data[np.ix_(rows, cols)]
    return out


def blend(t0: np.ndarray, t1: np.ndarray, w: np.ndarray) -> np.ndarray:
    """C = T1 * W + T0 * (1 - W), W clamped to [0, 1] (bary-comp's default), float64."""
    w = np.clip(w, 0.0, 1.0)
    return t1 * w + t0 * (1.0 - w)
