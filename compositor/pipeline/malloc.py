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

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD, _M_ARENA_MAX = -1, -3, -8
_done = False


def keep_freed_memory() -> None:
    """Apply the settings; call it before threads start (an arena a thread already has stays)."""
    global _done
    if _done:
        return
    _done = True
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("c")
    if not name:
        return
    try:
        libc = ctypes.CDLL(name)
        libc.mallopt(_M_ARENA_MAX, 1)
        libc.mallopt(_M_MMAP_THRESHOLD, 1 << 30)
        libc.mallopt(_M_TRIM_THRESHOLD, 1 << 31)
    except (OSError, AttributeError):
        pass
