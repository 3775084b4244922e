"""What a recipe holds, and where each setting of a render goes in its TOML text.

A :class:`Recipe` is a render named in full: its inputs (:class:`Inputs`, in one of the three
forms), every setting (:class:`RenderOptions`) and the output (``None``: the recipe names none,
``-o`` gives it). The TOML text has four parts: ``version``, ``[inputs]`` (the form's own keys,
with each input's layer, colour space and W chain), ``[render]`` (how inputs become the
composite) and ``[output]`` (the path and how it is encoded). :data:`SETTINGS` says, for every
field of :class:`RenderOptions` outside ``[inputs]``, its table, its type and its valid range;
reading and writing both follow it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from enum import StrEnum

from bary_comp.filters import Chain, parse
from bary_comp.filters.params import params_of
from bary_comp.pipeline.inputs import Inputs
from bary_comp.pipeline.options import ChainLike, RenderOptions
from bary_comp.settings import BlendSpace, CodecName, ExrCompression, ExrType, Missing, WeightPolicy

FORMAT_VERSION = 1
#: The first line of every recipe written (and how a recipe is told apart from other text).
MARKER = "# bary-comp recipe"


@dataclass(frozen=True)
class Recipe:
    """A whole render: the inputs, the settings and the output path (``None``: not named).

    Its normal form, which :func:`bary_comp.recipe.load_recipe` gives and
    :func:`bary_comp.recipe.recipe_toml` writes without loss: chains are a non-empty
    :class:`filters.Chain` or ``None``; the per-input fields of ``options`` (``t0_layer`` ...
    ``w_colorspace``, ``chain``) are those the inputs' form reads, the others at their defaults.
    """

    inputs: Inputs
    options: RenderOptions
    output: str | None = None


@dataclass(frozen=True)
class Setting:
    """One field of :class:`RenderOptions` in the ``[render]`` or ``[output]`` table."""

    name: str  # the field, and the key in the table
    table: str  # "render" or "output"
    kind: type | str  # "int", "float", "bool", "str", "path", "frames", or a StrEnum of choices
    optional: bool = False  # None is allowed (the key is left out)
    low: float | None = None  # inclusive range of a number
    high: float | None = None


SETTINGS: tuple[Setting, ...] = (
    Setting("frames", "render", "frames", optional=True),
    Setting("missing", "render", Missing),
    Setting("video_start", "render", "int", optional=True),
    Setting("video_fps", "render", "float", optional=True, low=0),
    Setting("ocio", "render", "path", optional=True),
    Setting("blend_space", "render", BlendSpace),
    Setting("working_space", "render", "str", optional=True),
    Setting("clamp_w", "render", "bool"),
    Setting("weights", "render", WeightPolicy),
    Setting("max_pixels", "render", "int", low=1),
    Setting("jobs", "render", "int", low=0),
    Setting("overwrite", "render", "bool"),
    Setting("skip_existing", "render", "bool"),
    Setting("display", "output", "str", optional=True),
    Setting("view", "output", "str", optional=True),
    Setting("exr_type", "output", ExrType),
    Setting("exr_compression", "output", ExrCompression),
    Setting("bit_depth", "output", "int", optional=True),
    Setting("png_compression", "output", "int", low=0, high=9),
    Setting("jpeg_quality", "output", "int", low=1, high=100),
    Setting("fps", "output", "float", optional=True, low=0, high=1000),
    Setting("crf", "output", "int", low=0, high=63),
    Setting("codec", "output", CodecName, optional=True),
    Setting("encoder_preset", "output", "str"),
    Setting("encoder_threads", "output", "int", low=0),
    Setting("encoder_lookahead_frames", "output", "int", optional=True, low=0, high=250),
)

#: The per-input fields of RenderOptions: written in ``[inputs]`` beside the input they belong to.
INPUT_FIELDS = ("t0_layer", "t1_layer", "w_layer", "t0_colorspace", "t1_colorspace", "w_colorspace", "chain")

#: The keys of the ``[output]`` table besides its settings.
OUTPUT_PATH_KEY = "path"

#: The keys of one ``[[inputs.light]]`` table: the fields of :class:`Light`.
LIGHT_KEYS = (
    "name",
    "painting",
    "weight",
    "chain",
    "painting_layer",
    "weight_layer",
    "painting_colorspace",
    "weight_colorspace",
)


def kind_name(kind: type | str) -> str:
    """The kind in words, for messages: ``"an integer"``, ``"one of error, hold, black"``."""
    if isinstance(kind, type) and issubclass(kind, StrEnum):
        return "one of " + ", ".join(kind)
    assert isinstance(kind, str), kind
    return {
        "int": "an integer",
        "float": "a number",
        "bool": "true or false",
        "str": "a string",
        "path": "a string (a path)",
        "frames": 'a frame set ("1001-1048", "1-100x2") or an array of frame numbers',
    }[kind]


def normal_chain(chain: ChainLike) -> Chain | None:
    """A chain in the recipe's normal form: ``None`` when empty, else a :class:`Chain`."""
    if chain is None:
        return None
    found = parse(chain) if isinstance(chain, str) else Chain(chain)
    return found if len(found) else None


def with_paths(chain: Chain | None, rebase: Callable[[str], str]) -> Chain | None:
    """``chain`` with every file a filter names (a paper texture) passed through ``rebase``."""
    if chain is None:
        return None
    out = []
    for f in chain:
        files = {p.name: rebase(v) for p in params_of(type(f)) if p.type == "path" and (v := getattr(f, p.name))}
        out.append(replace(f, **files) if files else f)  # type: ignore[type-var]  # filters are dataclasses
    return Chain(out)
