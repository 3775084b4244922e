"""Per-frame random state of the seeded filters."""

from __future__ import annotations

import numpy as np


def frame_rng(seed: int, frame: int) -> np.random.Generator:
    """``np.random.default_rng([seed, frame])``: a frame's pattern depends on nothing else.

    Never touches global random state, so the same (seed, frame) gives the same pattern
    whatever the order, chunking or parallelism of a run. Negative frame numbers are taken
    modulo 2**64 (non-negative frames are used as they are).
    """
    return np.random.default_rng([int(seed), int(frame) % (1 << 64)])
