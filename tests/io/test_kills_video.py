"""Video planes against BT.709 computed here in float64 (mutants of bary_comp/io/video_write.py that
survived the rest of the suite: docs/testing.md).

Y'CbCr is affine in R'G'B', so chroma of an averaged block equals the average of per-pixel
chroma: the reference converts every pixel, then averages 2x2 (4:2:0) or 2x1 (4:2:2) blocks."""

import numpy as np
import pytest

from bary_comp.io.video_write import planes_from_codes, to_planes

KR, KB = 0.2126, 0.0722
KG = 1 - KR - KB


def _reference(rgb, pix_fmt):
    """Unrounded planes: Y, Cb, Cr at 2**(bits - 8) times the 8-bit limited range."""
    bits = 10 if "10" in pix_fmt else 8
    s = 2.0 ** (bits - 8)
    rgb = np.clip(rgb.astype(np.float64), 0, 1)
    h, w = rgb.shape[:2]
    rgb = np.pad(
        rgb, ((0, h % 2 if "420" in pix_fmt else 0), (0, w % 2 if "444" not in pix_fmt else 0), (0, 0)), mode="edge"
    )
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    luma = KR * r + KG * g + KB * b
    y = 16 * s + 219 * s * luma
    cb = 128 * s + 224 * s * (b - luma) / (2 * (1 - KB))
    cr = 128 * s + 224 * s * (r - luma) / (2 * (1 - KR))
    if "444" not in pix_fmt:
        cb, cr = (0.5 * (p[:, 0::2] + p[:, 1::2]) for p in (cb, cr))
    if "420" in pix_fmt:
        cb, cr = (0.5 * (p[0::2] + p[1::2]) for p in (cb, cr))
    return y, cb, cr


def _rgb(h, w, seed):
    rgb = np.random.default_rng(seed).random((h, w, 3)).astype(np.float32)
    rgb[0, 0] = (1.5, -0.5, 0.25)  # out of range: clipped before the conversion
    return rgb


@pytest.mark.parametrize("pix_fmt", ["yuv420p", "yuv422p10le", "yuv444p10le"])
@pytest.mark.parametrize("size", [(6, 8), (5, 7), (4, 7), (5, 8)])
def test_float_planes_follow_bt709_limited_range(pix_fmt, size):
    rgb = _rgb(*size, seed=len(pix_fmt))
    got = to_planes(rgb, None, pix_fmt)
    assert len(got) == 3
    for plane, want in zip(got, _reference(rgb, pix_fmt)):
        assert plane.shape == want.shape and plane.dtype == (np.uint8 if pix_fmt == "yuv420p" else np.uint16)
        assert np.abs(plane - want).max() <= 0.5 + 1e-3


def test_alpha_plane_of_yuva():
    rgb = _rgb(4, 6, seed=1)
    alpha = np.random.default_rng(2).uniform(-0.2, 1.2, (4, 6, 1)).astype(np.float32)
    planes = to_planes(rgb, alpha, "yuva444p10le")
    assert len(planes) == 4
    np.testing.assert_array_equal(planes[3], np.rint(np.clip(alpha[..., 0].astype(np.float64), 0, 1) * 1023))
    opaque = to_planes(rgb, None, "yuva444p10le")[3]
    np.testing.assert_array_equal(opaque, np.full((4, 6), 1023))


@pytest.mark.parametrize("pix_fmt, top", [("gbrp16le", 65535), ("gbrap16le", 65535)])
def test_planar_rgb_is_g_b_r_in_full_range(pix_fmt, top):
    rgb = _rgb(3, 5, seed=3)
    alpha = np.random.default_rng(3).uniform(-0.5, 1.5, (3, 5, 1)).astype(np.float32)  # EXR alpha can be any value
    planes = to_planes(rgb, alpha, pix_fmt)
    codes = np.rint(np.clip(rgb.astype(np.float64), 0, 1) * top)
    a = np.rint(np.clip(alpha[..., 0].astype(np.float64), 0, 1) * top)
    want = [codes[..., 1], codes[..., 2], codes[..., 0]] + ([a] if pix_fmt.startswith("gbra") else [])
    assert len(planes) == len(want)
    for plane, w in zip(planes, want):
        np.testing.assert_array_equal(plane, w)


@pytest.mark.parametrize("pix_fmt", ["bgr0", "bgra"])
def test_packed_rgb_is_b_g_r_then_alpha(pix_fmt):
    rgb = _rgb(3, 5, seed=4)
    alpha = np.full((3, 5, 1), 0.5, np.float32) if pix_fmt == "bgra" else None
    if alpha is not None:
        alpha[0, :2, 0] = (-0.5, 1.5)  # out of range: clipped
    (packed,) = to_planes(rgb, alpha, pix_fmt)
    codes = np.rint(np.clip(rgb.astype(np.float64), 0, 1) * 255)
    a = np.full((3, 5), 128.0 if pix_fmt == "bgra" else 255.0)
    if alpha is not None:
        a[0, :2] = (0, 255)
    want = np.stack([codes[..., 2], codes[..., 1], codes[..., 0], a], axis=2).reshape(3, 20)
    np.testing.assert_array_equal(packed, want)
    codes8 = codes.astype(np.uint8)
    (fast,) = planes_from_codes(codes8, None if alpha is None else a[..., None].astype(np.uint8), pix_fmt)
    np.testing.assert_array_equal(fast, want)


@pytest.mark.parametrize("size", [(6, 8), (5, 7)])
def test_planes_from_codes_follow_bt709_limited_range(size):
    codes = np.rint(_rgb(*size, seed=5).clip(0, 1) * 255).astype(np.uint8)
    got = planes_from_codes(codes, None, "yuv420p")
    # Luma is exact; chroma comes from block means rounded to 8-bit codes first (OpenCV's resize).
    for plane, want, bound in zip(got, _reference(codes / 255.0, "yuv420p"), (0.5 + 1e-3, 1.0, 1.0)):
        assert plane.shape == want.shape and plane.dtype == np.uint8
        assert np.abs(plane - want).max() <= bound
