"""Pointwise kernels row by row at one vector phase (bary_comp.rowwise): a pixel's value does not
depend on the rows an array holds, for a kernel whose tail is rounded otherwise than its vector
loop, and for every kernel of the project that runs on bands."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp import rowwise as rowwise_module
from bary_comp.colour.config import LINEAR_REC709, SRGB, load_config
from bary_comp.colour.convert import conversion, display_view_kernel
from bary_comp.colour.file_primaries import matrix_kernel
from bary_comp.colour.transfer import linear_to_srgb, linear_to_srgb_uint8, srgb_to_linear
from bary_comp.filters import REC709_TO_XYZ, FrameContext, Gamma, Halftone, Hue, Levels, Saturation
from bary_comp.filters import colour as fcolour
from bary_comp.filters.bands import band_context
from bary_comp.io.dtype import to_half, to_uint
from bary_comp.pipeline.blend import blend_weights
from bary_comp.rowwise import GUARD_PIXELS, ROW_PIXELS, padded_width, rowwise

H, W = 37, 53  # odd sizes: a row is no whole number of vectors
#: Bands of rows [a, b): the first row, one inside, the last, one reaching the end, the frame.
BANDS = ((0, 1), (7, 20), (36, 37), (5, 37), (0, 37))


def frame(c: int = 3, seed: int = 0, width: int = W) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-0.1, 1.2, (H, width, c)).astype(np.float32)


def tail_and_phase(pixels: np.ndarray) -> np.ndarray:
    """A pointwise kernel as SIMD libraries are: values by position within the call, the last
    7 pixels (a scalar tail) and every 16th (a lane) computed otherwise."""
    out = pixels * np.float32(2)
    n = len(out)
    out[np.arange(n) % 16 == 15] += np.float32(0.25)
    out[n - 7 :] += np.float32(1)
    return out


def assert_bands_equal_the_whole(kernel, image: np.ndarray) -> None:
    whole = kernel(image)
    for a, b in BANDS:
        np.testing.assert_array_equal(kernel(image[a:b]), whole[a:b], err_msg=f"rows {a}:{b}")


@pytest.mark.parametrize("width", [W, 2 * ROW_PIXELS], ids=["padded", "rows-as-they-are"])
def test_a_kernel_with_a_tail_and_lanes_gives_a_band_the_whole_frames_values(width):
    x = frame(width=width)
    assert_bands_equal_the_whole(lambda image: rowwise(tail_and_phase, image), x)
    # The values are the kernel's own for a pixel in the vector loop at its column's lane.
    lane = (np.arange(width) % 16 == 15)[None, :, None]
    np.testing.assert_array_equal(rowwise(tail_and_phase, x), x * np.float32(2) + np.float32(0.25) * lane)
    # Without rowwise the kernel does depend on the rows: the test can tell.
    direct = tail_and_phase(x.reshape(-1, 1, 3)).reshape(x.shape)
    assert not np.array_equal(tail_and_phase(x[7:20].reshape(-1, 1, 3)).reshape(13, width, 3), direct[7:20])


@pytest.mark.parametrize("width", [W, 2 * ROW_PIXELS], ids=["padded", "rows-as-they-are"])
def test_the_kernel_sees_rows_at_one_phase_and_a_guard(monkeypatch, width):
    monkeypatch.setattr(rowwise_module, "_BLOCK_VALUES", 10 * 4 * padded_width(width))  # blocks of 10 rows
    seen = []

    def kernel(pixels):
        seen.append(pixels.shape)
        return pixels.copy()

    x = frame(c=4, width=width)
    np.testing.assert_array_equal(rowwise(kernel, x), x)
    pitch = padded_width(width)
    assert pitch % ROW_PIXELS == 0 and width <= pitch < width + ROW_PIXELS
    assert len(seen) == 4  # 37 rows
    for n, one, c in seen:
        assert (n - GUARD_PIXELS) % pitch == 0 and one == 1 and c == 4
    assert sum(n - GUARD_PIXELS for n, _, _ in seen) == H * pitch


def test_shapes_channels_and_dtypes():
    x = frame()
    np.testing.assert_array_equal(rowwise(lambda p: p + 1, x[:, :, 0]), x[:, :, 0] + 1)  # H x W
    np.testing.assert_array_equal(rowwise(lambda p: p + 1, x[0, :, 0]), x[0, :, 0] + 1)  # a vector
    assert rowwise(lambda p: p + 1, np.float32(2.5)) == np.float32(3.5)  # a scalar
    assert rowwise(lambda p: p, np.zeros((0, 4, 3), np.float32)).shape == (0, 4, 3)
    summed = rowwise(lambda p: p.sum(axis=2, dtype=np.float32), x, channels=1)
    np.testing.assert_array_equal(summed[:, :, 0], x.sum(axis=2, dtype=np.float32))
    codes = rowwise(lambda p: (p > 0.5).astype(np.uint8), x, dtype=np.uint8)
    assert codes.dtype == np.uint8 and np.array_equal(codes, (x > 0.5).astype(np.uint8))
    y = frame(seed=1)
    np.testing.assert_array_equal(rowwise(np.subtract, x, y), x - y)  # several images
    with pytest.raises(ValueError, match="differ"):
        rowwise(np.subtract, x, y[1:])
    with pytest.raises(ValueError, match="values"):
        rowwise(lambda p: p[:-1], x)


def test_hdr_nan_and_inf_reach_the_kernel_as_they_are():
    x = frame()
    x[3, W - 1] = (np.nan, np.inf, -np.inf)
    with np.errstate(invalid="ignore"):
        np.testing.assert_array_equal(rowwise(np.sqrt, np.abs(x)), np.sqrt(np.abs(x)))


CTX = {space: FrameContext(blend_space=space, rgb_to_xyz=REC709_TO_XYZ) for space in ("linear", "display")}
KERNELS = {
    "srgb_to_linear": srgb_to_linear,
    "linear_to_srgb": linear_to_srgb,
    "linear_to_srgb_uint8": linear_to_srgb_uint8,
    "to_half": to_half,
    "to_uint-8": lambda x: to_uint(np.clip(x, 0, 1), 8),
    "to_uint-10": lambda x: to_uint(np.clip(x, 0, 1), 10),
    "to_uint-16": lambda x: to_uint(np.clip(x, 0, 1), 16),
    "oklab_ab_transform": lambda x: fcolour.oklab_ab_transform(
        np.abs(x), REC709_TO_XYZ, np.array([[0, -1.3], [1.3, 0]])
    ),
    "luma": fcolour.luma,
    "file-primaries": matrix_kernel(np.array([[0.9, 0.1, 0.0], [0.05, 0.9, 0.05], [0.0, 0.2, 0.8]])),
    "file-primaries-grey": lambda x: matrix_kernel(np.eye(3) * 0.5)(x[:, :, :1]),
    "alpha-weight": lambda x: blend_weights(x, clamp=True, alpha_weight=True, finite=True),
    "hue": lambda x: Hue(40.0)(x, CTX["display"]),
    "saturation": lambda x: Saturation(1.6)(x, CTX["linear"]),
    "levels": lambda x: Levels(in_black=0.1, gamma=1.4)(x, CTX["linear"]),
    "gamma": lambda x: Gamma(2.2)(x, CTX["display"]),
}


@pytest.mark.cpu_levels
@pytest.mark.parametrize("name", KERNELS)
def test_the_projects_kernels_give_a_band_the_whole_frames_values(name):
    assert_bands_equal_the_whole(KERNELS[name], frame())


@pytest.mark.cpu_levels
@pytest.mark.parametrize("src, dst", [(LINEAR_REC709, "ACEScg"), ("ACEScg", SRGB)])
def test_ocio_conversions_give_a_band_the_whole_frames_values(src, dst):
    # OpenImageIO hands OCIO one scanline at a time: every row starts at the same offset.
    assert_bands_equal_the_whole(conversion(load_config(None), src, dst), frame())


@pytest.mark.cpu_levels
def test_a_display_view_gives_a_band_the_whole_frames_values():
    cfg = load_config(None)
    display = cfg.displays()[0]
    assert_bands_equal_the_whole(display_view_kernel(cfg, "ACEScg", display, cfg.views(display)[0]), frame())


@pytest.mark.cpu_levels
def test_the_halftone_screen_gives_a_band_the_whole_frames_values():
    f, ctx = Halftone(), FrameContext()
    x = np.clip(frame(), 0, 1)
    whole = f(x, ctx)
    for a, b in BANDS:
        np.testing.assert_array_equal(f(x[a:b], band_context(ctx, a, b, H)), whole[a:b])
