"""compute_once: one computation per key however many threads ask; failures are retried."""

import threading
import time

import pytest

from compositor.once import compute_once


def test_concurrent_callers_share_one_computation():
    memo, lock, calls = {}, threading.Lock(), []

    def slow():
        calls.append(1)
        time.sleep(0.05)
        return "value"

    results = []
    threads = [threading.Thread(target=lambda: results.append(compute_once(memo, lock, "k", slow))) for _ in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1
    assert sorted(results) == [("value", False)] * 5 + [("value", True)]
    assert compute_once(memo, lock, "k", slow) == ("value", False) and len(calls) == 1


def test_a_failure_reaches_the_caller_and_is_forgotten():
    memo, lock = {}, threading.Lock()

    def fail():
        raise ValueError("boom")

    with pytest.raises(ValueError, match="boom"):
        compute_once(memo, lock, "k", fail)
    assert "k" not in memo
    assert compute_once(memo, lock, "k", lambda: 3) == (3, True)
