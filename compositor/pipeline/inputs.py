"""The inputs of a composite as the user names them: a base painting, the paintings over it and
the weights between them, each with the settings that belong to that input alone.

Today's composite has one of each, C = T1*W + T0*(1-W): T0 is the base, T1 a painting, W a
weight. Several paintings (and several lights' weights) add entries to ``paintings`` and
``weights``; nothing else has to learn new names.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from enum import StrEnum

from compositor.pipeline.options import ChainLike, RenderOptions


class Role(StrEnum):
    base = "base"  # the painting the others are blended over (T0)
    painting = "painting"  # a painting blended in by a weight (T1)
    weight = "weight"  # the weights of a painting, in [0, 1] (W)


@dataclass(frozen=True)
class InputSpec:
    """One input: its label in messages, its path (directory, pattern, still or video) and how
    to read it."""

    label: str
    path: str
    role: Role
    layer: str | None = None  # EXR part or layer (None: RGB(A) of the first part)
    colorspace: str | None = None  # an OCIO name (None: from metadata or convention)
    chain: ChainLike = None  # weights only: the W filter chain

    @property
    def colorspace_option(self) -> str:
        """The command-line option that sets this input's colour space (named in messages)."""
        return f"--{self.label.lower()}-colorspace"


@dataclass(frozen=True)
class Inputs:
    base: InputSpec
    paintings: tuple[InputSpec, ...]
    weights: tuple[InputSpec, ...]

    def __iter__(self) -> Iterator[InputSpec]:
        yield self.base
        yield from self.paintings
        yield from self.weights

    def __getitem__(self, label: str) -> InputSpec:
        for spec in self:
            if spec.label == label:
                return spec
        raise KeyError(label)


def three_inputs(t0: str, t1: str, w: str, options: RenderOptions) -> Inputs:
    """T0, T1 and W with their per-input options: the one place those options are read."""
    return Inputs(
        base=InputSpec("T0", t0, Role.base, options.t0_layer, options.t0_colorspace),
        paintings=(InputSpec("T1", t1, Role.painting, options.t1_layer, options.t1_colorspace),),
        weights=(InputSpec("W", w, Role.weight, options.w_layer, options.w_colorspace, options.chain),),
    )
