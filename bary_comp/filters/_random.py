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


def uniform_rows(seed: int, frame: int, shape: tuple[int, ...], row0: int, rows: int) -> np.ndarray:
    """Rows ``[row0, row0 + rows)`` of ``frame_rng(seed, frame).random(shape, dtype=float32)``,
    without drawing the rows above: each float32 takes 32 bits, half of one PCG64 step, so the
    generator is advanced past ``row0`` rows (and half a step more for an odd count)."""
    rng = frame_rng(seed, frame)
    per_row = 1
    for n in shape[1:]:
        per_row *= int(n)
    skip = int(row0) * per_row
    if skip:
        bits = rng.bit_generator
        assert isinstance(bits, np.random.PCG64), "default_rng's generator, which can advance"
        bits.advance(skip // 2)
        if skip % 2:
            rng.random(1, dtype=np.float32)
    return rng.random((int(rows), *shape[1:]), dtype=np.float32)
