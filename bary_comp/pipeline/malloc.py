"""glibc malloc settings for frame-sized buffers (no effect off glibc).

Each frame allocates buffers of 6-35 MB. By default glibc maps and unmaps each of them, and the
page faults of fresh mappings cost more than the blend. Raising the mmap and trim thresholds
keeps freed buffers for reuse. That alone is not enough with worker threads: each thread gets
its own arena, made of heaps of at most 64 MB, and a heap is unmapped as soon as it empties, so
whole 1080p frames in a worker's arena are faulted in afresh on every frame (measured: 3.5 s of
system time on 48 frames with a blur, against 0.7 s). With one arena every thread reuses the
same pages. Peak memory is unchanged: the same buffers are reused.

A reused block still holds what an earlier frame left in it, in an order that depends on the
threads, so a render must write every byte before it reads it, or its output would change from
run to run. Video renders do: tests/pipeline/test_malloc.py renders the sample with malloc
filling every block with one byte and then with another (glibc's M_PERTURB, set as a tunable for
that test's processes) and gets the same file, and valgrind finds no read of unwritten heap
memory in FFmpeg or x264 on it. M_PERTURB is therefore not set here: it costs a memset on every
allocation and every free, about 15% of a 1080p PNG -> mp4 render on 2 cores.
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
    _mallopt((_M_ARENA_MAX, 1), (_M_MMAP_THRESHOLD, 1 << 30), (_M_TRIM_THRESHOLD, 1 << 31))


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
