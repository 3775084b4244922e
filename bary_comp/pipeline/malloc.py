"""glibc malloc settings for frame-sized buffers (no effect off glibc).

Each frame allocates buffers of 6-35 MB. By default glibc maps and unmaps each of them, and the
page faults of fresh mappings cost more than the blend. Raising the mmap and trim thresholds
keeps freed buffers for reuse. That alone is not enough with worker threads: each thread gets
its own arena, made of heaps of at most 64 MB, and a heap is unmapped as soon as it empties, so
whole 1080p frames in a worker's arena are faulted in afresh on every frame (measured: 3.5 s of
system time on 48 frames with a blur, against 0.7 s). With one arena every thread reuses the
same pages. Peak memory is unchanged: the same buffers are reused.
"""

from __future__ import annotations

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD, _M_PERTURB, _M_ARENA_MAX = -1, -3, -6, -8
_done = False
# The byte glibc fills allocated and freed blocks with under M_PERTURB.
_PERTURB_BYTE = 0x5A


def keep_freed_memory() -> None:
    """Apply the settings; call it before threads start (an arena a thread already has stays)."""
    global _done
    if _done:
        return
    _done = True
    _mallopt((_M_ARENA_MAX, 1), (_M_MMAP_THRESHOLD, 1 << 30), (_M_TRIM_THRESHOLD, 1 << 31))


def fill_reused_memory() -> None:
    """Fill every block malloc hands out with one byte instead of what it held before.

    libx264 (through libavcodec) reads some bytes it never wrote. Fresh mappings are zero, but
    with freed buffers kept for reuse those bytes are whatever an earlier frame left there,
    which depends on the order the threads ran in: the same frames gave a different H.264 file,
    up to 28 code values apart, on every run. Set before a video encoder opens; the memset per
    allocation costs about 8% of the CPU time of a 1080p EXR -> mp4 render (14.2 s against 13.2 s
    for 24 frames).
    """
    _mallopt((_M_PERTURB, _PERTURB_BYTE))


def _mallopt(*settings: tuple[int, int]) -> None:
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("c")
    if not name:
        return
    try:
        libc = ctypes.CDLL(name)
        for option, value in settings:
            libc.mallopt(option, value)
    except (OSError, AttributeError):
        pass
