"""Adjacent linear maps of the Oklab (a, b) plane run as one: ``hue,saturation`` in one pass.

A hue rotation in OkLCh and a chroma scaling are each a 2 x 2 matrix on Oklab's (a, b) plane,
applied between a cube root and a cube (``colour.oklab_ab_transform``). Two of them in a row
take linear RGB to Oklab, back to linear RGB, to Oklab again and back; the middle round trip is
the identity in exact arithmetic, so the pair is the one map of the product of their matrices,
at half the cost. Filters offer their matrix with ``oklab_ab_matrix()`` (None when they are
not such a map, e.g. ``space=hsv``).

The fused values differ from the filters run one by one only by float32 rounding (a few
1e-7). The render runs chains as written; the tuner's proxies (``bary_comp.lookdev.tune.proxy``),
an approximation already, run them fused.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import colour
from .base import Filter, FrameContext
from .chain import Chain
from .params import prepare_w


@dataclass(frozen=True)
class OklabPlane(Filter):
    """The filters ``parts``, each a linear map of the Oklab (a, b) plane, as one map (the
    product of their matrices). Prints as the filters it stands for; pointwise, per-pixel for
    NaN/Inf and greys kept exactly, as each part is; 1-channel W unchanged."""

    name: ClassVar[str] = "oklab_plane"
    pointwise: ClassVar[bool] = True

    parts: tuple[Filter, ...]

    def matrix(self) -> np.ndarray:
        ab = np.eye(2)
        for f in self.parts:
            m = _matrix_of(f)
            assert m is not None, "only maps of the Oklab plane are fused"
            ab = m @ ab  # the later filter applies to the earlier one's result
        return ab

    def apply(self, w: np.ndarray, ctx: FrameContext) -> np.ndarray:
        w = prepare_w(self.name, w)
        if w.shape[2] == 1:
            return w.copy()
        with np.errstate(all="ignore"):
            lin = colour.oklab_ab_transform(colour.to_linear(w, ctx), ctx.rgb_to_xyz, self.matrix())
            return np.ascontiguousarray(colour.from_linear(lin, ctx), dtype=np.float32)

    def __str__(self) -> str:
        return ",".join(str(f) for f in self.parts)


def _matrix_of(f: Filter) -> np.ndarray | None:
    """The filter's map of the Oklab (a, b) plane, None when it offers none."""
    method = getattr(f, "oklab_ab_matrix", None)
    return None if method is None else method()


def fuse_oklab_plane(chain: Chain) -> Chain:
    """``chain`` with every run of two or more adjacent Oklab-plane filters as one
    :class:`OklabPlane` (the chain itself when there is none)."""
    out: list[Filter] = []
    run: list[Filter] = []
    for f in [*chain, None]:
        if f is not None and _matrix_of(f) is not None:
            run.append(f)
            continue
        out.extend([OklabPlane(tuple(run))] if len(run) > 1 else run)
        run = []
        if f is not None:
            out.append(f)
    return chain if len(out) == len(chain) else Chain(out)


__all__ = ["OklabPlane", "fuse_oklab_plane"]
