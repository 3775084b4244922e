"""Adjacent Oklab-plane filters fused into one pass (what the tuner's proxies run): the values of
the filters one by one, to float32 rounding; which runs are fused; what stays as it was."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp import filters
from bary_comp.filters import FrameContext, Hue, Saturation
from bary_comp.filters.oklab_plane import OklabPlane, fuse_oklab_plane
from tests.filters import references as ref
from tests.filters.helpers import smooth
from tests.filters.test_filters_hue_saturation import P3_TO_XYZ


def test_a_fused_pair_is_the_reference_hue_then_chroma(rng):
    """Anchor: numpy's float64 OkLCh rotation, then the chroma scaling, of the same W."""
    w = smooth(rng)
    fused = OklabPlane((Hue(75.0), Saturation(1.6)))
    want = ref.saturation_oklch(ref.hue_oklch(w, 75.0), 1.6)
    np.testing.assert_allclose(fused(w, FrameContext(blend_space="linear")), want, atol=2e-5)


@pytest.mark.cpu_levels
@pytest.mark.parametrize("matrix", [filters.REC709_TO_XYZ, P3_TO_XYZ], ids=["rec709", "p3"])
@pytest.mark.parametrize("blend_space", ["linear", "display"])
def test_fused_equals_the_filters_one_by_one(matrix, blend_space, rng):
    ctx = FrameContext(blend_space=blend_space, rgb_to_xyz=matrix)
    w = smooth(rng)
    w[0, :4] = [[-0.2, 0.5, 1.3], [np.nan, 0.5, 0.5], [np.inf, 0.1, 0.2], [0.4, 0.4, 0.4]]  # HDR, NaN, Inf, grey
    parts = (Hue(40.0), Saturation(0.3), Hue(-110.0))
    one_by_one = w
    for f in parts:
        one_by_one = f(one_by_one, ctx)
    got = OklabPlane(parts)(w, ctx)
    assert got.dtype == np.float32 and got.shape == w.shape
    finite = np.isfinite(one_by_one).all(axis=2)
    np.testing.assert_allclose(got[finite], one_by_one[finite], atol=1e-5)
    assert np.isfinite(got[1:]).all()  # NaN and Inf stay in their own pixels
    if blend_space == "linear":  # greys exactly as they were (display adds the curve's round trip)
        np.testing.assert_array_equal(got[0, 3], w[0, 3])


def test_one_channel_w_is_unchanged(rng):
    w = smooth(rng, c=1)
    np.testing.assert_array_equal(OklabPlane((Hue(90.0), Saturation(2.0)))(w, FrameContext()), w)


def test_runs_of_two_or_more_are_fused_and_print_as_written():
    chain = filters.parse("hue=shift_deg=10,saturation=factor=2,blur,hue=space=hsv,hue,saturation,invert,hue")
    fused = fuse_oklab_plane(chain)
    assert [type(f).__name__ for f in fused] == ["OklabPlane", "Blur", "Hue", "OklabPlane", "Invert", "Hue"]
    assert str(fused) == str(chain) and fused.pointwise is False
    assert fused.filters[0].parts == chain.filters[:2]
    # hsv is not a map of the Oklab plane: it breaks a run
    hsv = filters.parse("hue,hue=space=hsv,saturation")
    assert fuse_oklab_plane(hsv) is hsv
    assert fuse_oklab_plane(filters.parse("saturation=space=hsv,saturation=space=hsv")).filters[0].name == "saturation"
