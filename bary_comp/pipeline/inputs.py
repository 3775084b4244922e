"""The inputs of a composite as the user names them: a base painting, the paintings over it and
the weights between them, each with the settings that belong to that input alone.

Three forms, one structure:

- one light (today's composite, C = T1*W + T0*(1-W)): ``T0``, one painting ``T1``, one weight
  ``W`` (:func:`three_inputs`);
- several lights, C = T0 + sum_i W_i*(T1_i - T0): the base ``T0`` and, per light, a painting
  ``T1:<name>`` and a weight ``W:<name>``; ``paintings[i]`` goes with ``weights[i]``
  (:func:`light_inputs`);
- a tonal ramp, C = sum_k B_k(W)*P_k: the base ``P0`` (the painting at W = 0), the paintings
  ``P1 ... P(N-1)`` and one weight ``W``; ``ramp`` holds the knots and the basis
  (:func:`ramp_inputs`).

The code that plans, loads and blends iterates over these fields; nothing else learns new names.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from enum import StrEnum

from bary_comp.pipeline.options import ChainLike, RenderOptions
from bary_comp.settings import RampBasis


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
    light: str | None = None  # the light a painting or weight belongs to (several lights)

    @property
    def colorspace_option(self) -> str:
        """The command-line option that sets this input's colour space (named in messages)."""
        if self.light is not None:
            return f"--light-colorspace {self.light}:{self.role.value}=NAME"
        return f"--{self.label.lower()}-colorspace"


@dataclass(frozen=True)
class Light:
    """One light as the user gives it: a name, its lit painting and its weight render, each
    with its own layer and colour space, and the weight's own W chain."""

    name: str
    painting: str
    weight: str
    chain: ChainLike = None
    painting_layer: str | None = None
    weight_layer: str | None = None
    painting_colorspace: str | None = None
    weight_colorspace: str | None = None


@dataclass(frozen=True)
class Ramp:
    """A tonal ramp's knots (one per painting, increasing, the W value that gives each
    painting) and its basis."""

    knots: tuple[float, ...]
    basis: RampBasis | str = RampBasis.linear  # a name is checked by the pre-flight


@dataclass(frozen=True)
class Inputs:
    base: InputSpec
    paintings: tuple[InputSpec, ...]
    weights: tuple[InputSpec, ...]
    ramp: Ramp | None = field(default=None)  # None: paintings[i] is blended in by weights[i]

    def __iter__(self) -> Iterator[InputSpec]:
        yield self.base
        yield from self.paintings
        yield from self.weights

    def __getitem__(self, label: str) -> InputSpec:
        for spec in self:
            if spec.label == label:
                return spec
        raise KeyError(label)

    @property
    def is_three(self) -> bool:
        """Today's composite: one painting, one weight, no ramp (or a ramp of two at 0 and 1)."""
        one = len(self.paintings) == 1 and len(self.weights) == 1
        return one and (self.ramp is None or self.ramp.knots == (0, 1))


def even_knots(count: int) -> tuple[float, ...]:
    """Knots evenly spaced over [0, 1], one per painting of a ramp (``(0.0, 0.5, 1.0)`` for three)."""
    if count < 2:
        return (0.0,) * count  # a ramp this short is refused by the pre-flight
    return tuple(k / (count - 1) for k in range(count))


def three_inputs(t0: str, t1: str, w: str, options: RenderOptions) -> Inputs:
    """T0, T1 and W with their per-input options: the one place those options are read."""
    return Inputs(
        base=InputSpec("T0", t0, Role.base, options.t0_layer, options.t0_colorspace),
        paintings=(InputSpec("T1", t1, Role.painting, options.t1_layer, options.t1_colorspace),),
        weights=(InputSpec("W", w, Role.weight, options.w_layer, options.w_colorspace, options.chain),),
    )


def light_inputs(t0: str, lights: Sequence[Light], options: RenderOptions) -> Inputs:
    """The base painting (with T0's options) and one painting and one weight per light."""
    return Inputs(
        base=InputSpec("T0", t0, Role.base, options.t0_layer, options.t0_colorspace),
        paintings=tuple(
            InputSpec(f"T1:{x.name}", x.painting, Role.painting, x.painting_layer, x.painting_colorspace, light=x.name)
            for x in lights
        ),
        weights=tuple(
            InputSpec(f"W:{x.name}", x.weight, Role.weight, x.weight_layer, x.weight_colorspace, x.chain, x.name)
            for x in lights
        ),
    )


def ramp_inputs(paintings: Sequence[str], w: str, ramp: Ramp, options: RenderOptions) -> Inputs:
    """Paintings P0 ... P(N-1) along one weight W (with W's options and chain)."""
    first, *rest = paintings
    return Inputs(
        base=InputSpec("P0", first, Role.base),
        paintings=tuple(InputSpec(f"P{k}", path, Role.painting) for k, path in enumerate(rest, start=1)),
        weights=(InputSpec("W", w, Role.weight, options.w_layer, options.w_colorspace, options.chain),),
        ramp=ramp,
    )
