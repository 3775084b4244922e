"""An ordered, immutable chain of filters."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from .base import DEFAULT_CONTEXT, Filter, Footprint, FrameContext
from .errors import FilterError
from .params import prepare_w


def _as_filters(items: object, what: str) -> tuple[Filter, ...]:
    if isinstance(items, Chain):
        return items.filters
    if isinstance(items, Filter):
        return (items,)
    if isinstance(items, (str, bytes)) or not isinstance(items, Iterable):
        raise FilterError(f"{what} must be filters, got {type(items).__name__}")
    out: list[Filter] = []
    for f in items:
        if isinstance(f, Chain):
            out.extend(f.filters)
        elif isinstance(f, Filter):
            out.append(f)
        else:
            raise FilterError(f"{what} must hold filters, got {type(f).__name__}")
    return tuple(out)


@dataclass(frozen=True, init=False)
class Chain:
    """Filters applied in order: ``Chain([hue, blur])(w, ctx)``.

    ``chain + [filters]``, ``chain + chain`` and ``chain + filter`` make longer chains;
    ``str(chain)`` is its FFmpeg-style filtergraph (``parse(str(chain)) == chain``), the empty
    chain being ``""``. ``radius_frames`` is the sum over the filters: a temporal filter after
    another needs the earlier one's output on its whole window. Calling a chain passes the same
    ``ctx`` to every filter; temporal filters then see only the ``ctx.neighbours`` given (the
    pipeline, not the chain, evaluates temporal windows).
    """

    filters: tuple[Filter, ...] = ()

    # takes any iterable of filters and chains, or one filter; always stores a tuple
    def __init__(self, filters: Iterable[Filter | Chain] | Filter = ()) -> None:
        object.__setattr__(self, "filters", _as_filters(filters, "a chain"))

    def __iter__(self) -> Iterator[Filter]:
        return iter(self.filters)

    def __len__(self) -> int:
        return len(self.filters)

    def __getitem__(self, i):
        got = self.filters[i]
        return Chain(got) if isinstance(i, slice) else got

    def __add__(self, other: object) -> Chain:
        try:
            return Chain(self.filters + _as_filters(other, "what is added to a chain"))
        except FilterError:
            return NotImplemented

    def __radd__(self, other: object) -> Chain:
        try:
            return Chain(_as_filters(other, "what is added to a chain") + self.filters)
        except FilterError:
            return NotImplemented

    @property
    def radius_frames(self) -> int:
        return sum(f.radius_frames for f in self.filters)

    @property
    def pointwise(self) -> bool:
        """Whether every filter is pointwise (the chain can run on bands of rows)."""
        return all(f.pointwise for f in self.filters)

    def footprint(self, height: int, width: int) -> Footprint:
        """The filters' footprints combined: halos add up (each filter's output is exact on
        fewer rows of the band than its input), and any whole-frame filter makes the chain
        whole-frame, naming the first such filter in ``by``."""
        if not self.filters:
            return Footprint()
        fp = self.filters[0].footprint(height, width)
        for f in self.filters[1:]:
            fp = fp.then(f.footprint(height, width))
        return fp

    def __str__(self) -> str:
        return ",".join(str(f) for f in self.filters)

    def __call__(self, w: np.ndarray, ctx: FrameContext | None = None) -> np.ndarray:
        ctx = DEFAULT_CONTEXT if ctx is None else ctx
        if not self.filters:
            return np.array(prepare_w("chain", w), dtype=np.float32)
        for f in self.filters:
            w = f(w, ctx)
        return w
