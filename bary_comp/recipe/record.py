"""The recipe every output records: the TOML text of a recipe that renders the same output again.

It goes where each format keeps text: the ``bary-comp:recipe`` attribute of an EXR header, a PNG
iTXt chunk of that name, a TIFF's or JPEG's ImageDescription, a DPX's user data and a video
container's ``bary-comp:recipe`` tag (mp4 and mov keep it with ``movflags=use_metadata_tags``).
HDR keeps no text.

Paths in it are absolute. It leaves out what belongs to one run rather than to the output: the
output's own path (the file is where it is; ``bary-comp inspect`` puts it back), the frames of
an image sequence (each file is one frame; a video or a single image records its frames),
``jobs``, ``overwrite`` and ``skip_existing``. So farm chunks, resumed runs and renders into another folder write the
same bytes.
"""

from __future__ import annotations

import os
from dataclasses import replace

from bary_comp.pipeline.inputs import Inputs, InputSpec
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.output import OutputPlan
from bary_comp.recipe.model import Recipe, normal_chain, with_paths
from bary_comp.recipe.write import recipe_toml

RECIPE_KEY = "bary-comp:recipe"
# Where formats without free-form attributes keep the text (OpenImageIO drops other names).
_FORMAT_FIELDS = {
    ".tif": "ImageDescription",
    ".tiff": "ImageDescription",
    ".jpg": "ImageDescription",
    ".jpeg": "ImageDescription",
    ".dpx": "dpx:UserData",
}


def _absolute(spec: InputSpec) -> InputSpec:
    return replace(spec, path=os.path.abspath(spec.path), chain=with_paths(normal_chain(spec.chain), os.path.abspath))


def recorded_recipe(inputs: Inputs, options: RenderOptions, *, one_file: bool) -> Recipe:
    """The recipe a render of ``inputs`` records in its output, a video or single image
    (``one_file``) or an image sequence (see the module's notes)."""
    specs = Inputs(
        base=_absolute(inputs.base),
        paintings=tuple(map(_absolute, inputs.paintings)),
        weights=tuple(map(_absolute, inputs.weights)),
        ramp=inputs.ramp,
    )
    opts = replace(
        options,
        frames=options.frames if one_file else None,
        ocio=None if options.ocio is None else os.path.abspath(options.ocio),
        chain=with_paths(normal_chain(options.chain), os.path.abspath),
        jobs=0,
        overwrite=False,
        skip_existing=False,
    )
    return Recipe(specs, opts, None)


def with_recipe(out: OutputPlan, inputs: Inputs, options: RenderOptions) -> OutputPlan:
    """``out`` with the recorded recipe in its metadata."""
    text = recipe_toml(recorded_recipe(inputs, options, one_file=out.pattern is None))
    entries: tuple[tuple[str, object], ...] = ((RECIPE_KEY, text),)
    field = _FORMAT_FIELDS.get(out.extension)
    if field == "dpx:UserData":
        entries += ((field, text.encode("utf-8")),)
    elif field is not None:
        entries += ((field, text),)
    return replace(out, metadata=out.metadata + entries)


def video_tags(out: OutputPlan) -> dict[str, str]:
    """The container tags of a video output that carry its recipe."""
    return {name: str(value) for name, value in out.metadata if name == RECIPE_KEY}
