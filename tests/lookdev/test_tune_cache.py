"""The tuner's byte-bounded LRU: each key computed once, even when asked for concurrently;
least recently used values dropped once over budget; the newest always kept."""

import threading

import pytest

from bary_comp.lookdev.tune.cache import ByteLRU


def test_concurrent_requests_share_one_computation():
    cache = ByteLRU(1000, len)
    calls, started, gate = [], threading.Event(), threading.Event()

    def compute():
        calls.append(1)
        started.set()
        gate.wait(60)  # safety net only: released as soon as every thread has asked
        return b"x" * 10

    results = []
    threads = [threading.Thread(target=lambda: results.append(cache.get("k", compute))) for _ in range(4)]
    for t in threads:
        t.start()
    assert started.wait(60)  # safety net only
    gate.set()
    for t in threads:
        t.join(60)
    assert calls == [1] and results == [b"x" * 10] * 4 and cache.bytes == 10


def test_least_recently_used_go_first_and_the_newest_stays():
    cache = ByteLRU(25, len)
    for key in "abc":
        cache.get(key, lambda: b"x" * 10)
    assert len(cache) == 2 and cache.bytes == 20  # "a" went: 30 bytes > 25
    cache.get("b", lambda: pytest.fail("b is cached"))  # "b" is now the most recent
    cache.get("d", lambda: b"y" * 10)
    assert cache.get("b", lambda: b"recomputed") == b"x" * 10  # "c" went, not "b"
    cache.get("huge", lambda: b"z" * 100)
    assert len(cache) == 1 and cache.bytes == 100


def test_a_failure_reaches_the_caller_and_is_not_kept():
    cache = ByteLRU(100, len)

    def fail():
        raise ValueError("bad frame")

    with pytest.raises(ValueError, match="bad frame"):
        cache.get("k", fail)
    assert cache.get("k", lambda: b"ok") == b"ok" and cache.bytes == 2
