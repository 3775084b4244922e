"""Shared fixtures: small image files written with OpenImageIO."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import settings

from tests.imagefiles import write_file, write_sequence

# Property tests are reproducible: the examples come from a fixed derivation of each test's
# name (derandomize), not from a fresh random seed per run, and no example database carries
# state between runs. Each test's @settings sets its own fixed max_examples; a failure prints
# the falsifying example and the blob that replays it.
settings.register_profile("bary-comp", derandomize=True, database=None, print_blob=True)
settings.load_profile("bary-comp")


@pytest.fixture
def seqs(tmp_path):
    """Three small PNG sequences T0/T1/W (frames 1001-1004) and their float contents."""
    rng = np.random.default_rng(7)
    data = {}
    for label in ("T0", "T1", "W"):
        frames = {}
        for f in range(1001, 1005):
            frames[f] = rng.integers(0, 256, size=(12, 16, 3)).astype(np.uint8)
        write_sequence(tmp_path / label, "x", frames)
        data[label] = frames
    return tmp_path, data


@pytest.fixture(autouse=True)
def _no_ocio_env(monkeypatch):
    monkeypatch.delenv("OCIO", raising=False)
    yield


__all__ = ["write_file", "write_sequence", "os"]
