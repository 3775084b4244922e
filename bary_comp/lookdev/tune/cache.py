"""A byte-bounded LRU of computed values, each computed once even when asked for concurrently.

The tuner's page asks for several views of one frame at once, and during playback for frames
ahead of the playhead; the cache keeps what was computed within a fixed number of bytes, so the
server's memory does not grow with the length of the sequence or of a session.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

from bary_comp.pipeline.once import compute_once

T = TypeVar("T")


class ByteLRU:
    """Values by key, least recently used dropped first once they hold more than ``budget`` bytes
    (the newest value is always kept, whatever its size)."""

    def __init__(self, budget: int, size_of: Callable[[Any], int]):
        self._budget = int(budget)
        self._size_of = size_of
        self._items: OrderedDict = OrderedDict()  # key -> Future (see compute_once)
        self._sizes: dict = {}
        self._bytes = 0
        self._lock = threading.Lock()

    @property
    def bytes(self) -> int:
        return self._bytes

    def __len__(self) -> int:
        return len(self._items)

    def get(self, key: Hashable, compute: Callable[[], T]) -> T:
        value, computed = compute_once(self._items, self._lock, key, compute)
        with self._lock:
            if not computed:
                if key in self._items:
                    self._items.move_to_end(key)
                return value
            if key not in self._items:  # evicted while it was computed: keep no account of it
                return value
            size = self._size_of(value)
            self._sizes[key] = size
            self._bytes += size
            while self._bytes > self._budget and len(self._items) > 1:
                old, _ = self._items.popitem(last=False)
                self._bytes -= self._sizes.pop(old, 0)
        return value


__all__ = ["ByteLRU"]
