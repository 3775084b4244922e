"""Reading back the recipe an output recorded (:mod:`compositor.recipe.record`): from a file, a
sequence (its first frame on disk) or a video, as a :class:`Recipe` that renders that output again.
"""

from __future__ import annotations

import os
from dataclasses import replace

from compositor.errors import BaryCompError, InputError
from compositor.io.formats import is_video_name
from compositor.io.sequence import format_frames, resolve_source
from compositor.recipe.model import MARKER, Recipe
from compositor.recipe.read import loads_recipe
from compositor.recipe.record import RECIPE_KEY


def recorded_text(path: str) -> str:
    """The recipe text one output file holds; InputError when it holds none."""
    text = _video_text(path) if is_video_name(path) else _image_text(path)
    if text is None:
        raise InputError(
            "holds no bary-comp recipe (written by another program, by an older bary-comp, or as HDR)", path=path
        )
    return text


def _video_text(path: str) -> str | None:
    import av

    try:
        with av.open(path) as container:
            tags = dict(container.metadata)
    except (OSError, av.FFmpegError) as exc:
        raise InputError(f"cannot read the video ({exc})", path=path) from None
    # Matroska stores tag names in capitals.
    return next((v for k, v in tags.items() if k.lower() == RECIPE_KEY), None)


def _image_text(path: str) -> str | None:
    import numpy as np
    import OpenImageIO as oiio

    image = oiio.ImageInput.open(path)
    if image is None:
        raise InputError(f"cannot read the image ({oiio.geterror()})", path=path)
    try:
        spec = image.spec()
        found = spec.getattribute(RECIPE_KEY)
        if isinstance(found, str):
            return found
        data = spec.getattribute("dpx:UserData")
        if data is not None:
            found = np.asarray(data, dtype=np.uint8).tobytes().decode("utf-8", errors="replace")
        else:
            found = spec.getattribute("ImageDescription")
        return found if isinstance(found, str) and found.startswith(MARKER) else None
    finally:
        image.close()


def recorded_recipe_of(spec: str) -> Recipe:
    """The recipe that renders the output ``spec`` again: a file, a sequence pattern or folder
    (the recipe of its first frame on disk, for the frames on disk) or a video; the output's
    path is put back (a recipe records none)."""
    try:
        source = resolve_source("output", spec)
    except BaryCompError as exc:
        raise InputError(
            f"not an output bary-comp can read: {exc.message.removeprefix('output: ')}", path=spec
        ) from None
    frames: str | None = None
    if source.is_video or source.is_still:
        first = output = source.path(0)
    elif not source.frames:
        raise InputError(f"no frames of {source.pattern} exist on disk", path=spec)
    else:
        first, output = source.path(source.frames[0]), str(source.pattern)
        frames = format_frames(source.frames)
    text = recorded_text(first)
    recipe = loads_recipe(text, f"{first} (its recorded recipe)", folder=os.path.dirname(os.path.abspath(first)))
    options = recipe.options if frames is None else replace(recipe.options, frames=frames)
    return Recipe(recipe.inputs, options, os.path.abspath(output))
