"""What a test does when the machine lacks something it needs (root, a mount, a browser)."""

import os

import pytest


def unavailable(reason: str):
    """Skip with ``reason`` on a developer's machine; fail under CI (``CI`` set), where the test
    must run: a CI without root or a browser would otherwise pass without testing."""
    if os.environ.get("CI"):
        pytest.fail(f"CI must run this test: {reason}")
    pytest.skip(reason)
