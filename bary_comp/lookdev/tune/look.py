"""What the tuner's page tunes: a W chain per weight and, for a tonal ramp, the ramp's knots.

With T0, T1 and W a look is W's chain alone and prints as that chain, so the caches and the page
see what they always saw; with several lights each weight (``W:<name>``) has its own chain, and
a ramp's knots may move too. A look turns a plan into the plan of that look (:func:`plan_of`),
which :class:`~bary_comp.pipeline.runner.FrameStages` renders as a render would.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from bary_comp import filters


@dataclass(frozen=True)
class Look:
    """A chain per weight, in the order of the plan's ``specs.weights``, and a ramp's knots
    (None: the plan's own, or no ramp)."""

    chains: tuple[filters.Chain, ...]
    knots: tuple[float, ...] | None = None

    @property
    def chain(self) -> filters.Chain:
        """The first weight's chain (W's)."""
        return self.chains[0]

    def __str__(self) -> str:
        if len(self.chains) == 1 and self.knots is None:
            return str(self.chains[0])
        # "(no filters)" for an empty chain: the text goes in an HTTP header, which drops the
        # blank a last empty chain would leave.
        text = "; ".join(str(c) or "(no filters)" for c in self.chains)
        return text if self.knots is None else f"{text}; knots={','.join(f'{k:g}' for k in self.knots)}"


def plan_of(plan, look: Look):
    """``plan`` with the look's chains (and knots) in place of its own."""
    specs = plan.specs
    if look.knots is not None:
        specs = dataclasses.replace(specs, ramp=dataclasses.replace(specs.ramp, knots=look.knots))
    return dataclasses.replace(plan, chain=look.chains[0], other_chains=tuple(look.chains[1:]), specs=specs)


__all__ = ["Look", "plan_of"]
