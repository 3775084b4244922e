"""Fixtures of the filter tests (small arrays: the suite must stay fast)."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.filters import FrameContext


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240601)


@pytest.fixture(params=["linear", "display"])
def ctx(request) -> FrameContext:
    return FrameContext(frame=5, blend_space=request.param)
