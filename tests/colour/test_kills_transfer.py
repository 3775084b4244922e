"""The sRGB curve against IEC 61966-2-1 computed here in float64 (mutants of
bary_comp/colour/transfer.py that survived the rest of the suite: docs/testing.md)."""

import numpy as np
import pytest

from bary_comp.colour.transfer import decode_lut, linear_to_srgb, linear_to_srgb_uint8, srgb_to_linear


def _decode(v):
    a = np.abs(v)
    return np.sign(v) * np.where(a <= 0.04045, a / 12.92, ((a + 0.055) / 1.055) ** 2.4)


def _encode(v):
    a = np.abs(v)
    return np.sign(v) * np.where(a <= 0.0031308, a * 12.92, 1.055 * a ** (1 / 2.4) - 0.055)


def test_both_directions_over_several_strips():
    # 3 x 65536 + 17 values: every strip of the kernels, and a short last one.
    x = np.linspace(-1.5, 4.0, 3 * 65536 + 17, dtype=np.float32).reshape(-1, 1, 1)
    np.testing.assert_allclose(srgb_to_linear(x), _decode(x.astype(np.float64)), rtol=2e-6, atol=1e-7)
    np.testing.assert_allclose(linear_to_srgb(x), _encode(x.astype(np.float64)), rtol=2e-6, atol=1e-7)


@pytest.mark.parametrize("bits, srgb", [(8, True), (8, False), (16, True), (16, False)])
def test_lookup_tables_are_exact_and_read_only(bits, srgb):
    table = decode_lut(bits, srgb)
    codes = np.arange(2**bits) / (2**bits - 1)
    np.testing.assert_allclose(table, _decode(codes) if srgb else codes, rtol=1e-6, atol=1e-9)
    # Shared by every frame of every input: one write would change all later frames.
    assert not table.flags.writeable


def test_8_bit_encoding_rounds_to_nearest_and_clips():
    x = np.concatenate(
        [
            np.array([-1.0, np.nan, 0.0, 0.0031308, 0.5, 1.0, 7.0, np.inf], np.float32),
            np.random.default_rng(4).random(1000, dtype=np.float32) ** 3,
        ]
    ).reshape(4, -1, 2)
    got = linear_to_srgb_uint8(x)
    want = np.rint(np.clip(_encode(np.nan_to_num(x.astype(np.float64), nan=0.0, posinf=1.0)), 0, 1) * 255)
    assert got.dtype == np.uint8 and got.shape == x.shape
    # OpenCV's float32 power may land a value on the other side of a rounding tie.
    assert np.abs(got.astype(int) - want).max() <= 1
    assert np.mean(got != want) < 0.01
