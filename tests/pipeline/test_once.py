"""compute_once: one computation per key however many threads ask; failures are retried."""

import threading

import pytest

from bary_comp.pipeline.once import compute_once

CALLERS = 6


class WatchedMemo(dict):
    """A memo that tells when every caller has looked its key up (each does so once, under
    the lock), so the computation can be held until then without guessing a duration."""

    def __init__(self):
        super().__init__()
        self.lookups = 0
        self.all_looked_up = threading.Event()

    def get(self, key, default=None):
        self.lookups += 1
        if self.lookups == CALLERS:
            self.all_looked_up.set()
        return super().get(key, default)


def test_concurrent_callers_share_one_computation():
    memo, lock, calls = WatchedMemo(), threading.Lock(), []

    def slow():
        calls.append(1)
        # Every other caller asks while this computation runs (the wait is a safety net only).
        assert memo.all_looked_up.wait(timeout=600)
        return "value"

    results = []
    threads = [
        threading.Thread(target=lambda: results.append(compute_once(memo, lock, "k", slow))) for _ in range(CALLERS)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1
    assert sorted(results) == [("value", False)] * (CALLERS - 1) + [("value", True)]
    assert compute_once(memo, lock, "k", slow) == ("value", False) and len(calls) == 1


def test_a_failure_reaches_the_caller_and_is_forgotten():
    memo, lock = {}, threading.Lock()

    def fail():
        raise ValueError("boom")

    with pytest.raises(ValueError, match="boom"):
        compute_once(memo, lock, "k", fail)
    assert "k" not in memo
    assert compute_once(memo, lock, "k", lambda: 3) == (3, True)
