"""Values computed once per key and shared between threads (the others wait for the first)."""

from __future__ import annotations

import threading
from collections.abc import Callable, MutableMapping
from concurrent.futures import Future
from typing import TypeVar

T = TypeVar("T")


def compute_once(memo: MutableMapping, lock: threading.Lock, key, compute: Callable[[], T]) -> tuple[T, bool]:
    """The value of ``key`` in ``memo`` (a mapping of futures guarded by ``lock``): the first
    caller computes it, callers meanwhile wait for it, later ones get it at once. A failure
    reaches every waiter and is forgotten, so a later call tries again. Returns the value and
    whether this call computed it."""
    with lock:
        found = memo.get(key)
        owner = found is None
        future: Future = Future() if found is None else found
        if owner:
            memo[key] = future
    if not owner:
        return future.result(), False
    try:
        value = compute()
    except BaseException as exc:
        future.set_exception(exc)
        with lock:
            memo.pop(key, None)
        raise
    future.set_result(value)
    return value, True
