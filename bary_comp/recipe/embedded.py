"""Reading back the recipe an output recorded (:mod:`bary_comp.recipe.record`): from a file, a
sequence (its first frame on disk) or a video, as a :class:`Recipe` that renders that output again.
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import Any

from bary_comp.errors import BaryCompError, InputError
from bary_comp.io.formats import is_video_name
from bary_comp.io.probe import read_props
from bary_comp.io.sequence import format_frames, resolve_source
from bary_comp.io.video_probe import container_tags
from bary_comp.recipe.model import MARKER, Recipe
from bary_comp.recipe.read import loads_recipe
from bary_comp.recipe.record import RECIPE_KEY
from bary_comp.settings import DEFAULT_MAX_PIXELS


def recorded_text(path: str) -> str:
    """The recipe text one output file holds; InputError when it holds none."""
    if is_video_name(path):
        text = container_tags(path).get(RECIPE_KEY)
    else:
        attributes: dict[str, Any] = dict(read_props(path, max_pixels=DEFAULT_MAX_PIXELS).attributes)
        text = attributes.get(RECIPE_KEY)
        if text is None and "dpx:UserData" in attributes:
            text = bytes(attributes["dpx:UserData"]).decode("utf-8", errors="replace")
        elif text is None:
            text = attributes.get("ImageDescription")
    if not isinstance(text, str) or not text.startswith(MARKER):
        raise InputError(
            "holds no bary-comp recipe (written by another program, by an older bary-comp, or as HDR)", path=path
        )
    return text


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
