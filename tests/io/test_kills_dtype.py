"""Integer normalisation and quantisation against numpy (mutants of bary_comp/io/dtype.py that
survived the rest of the suite: docs/testing.md)."""

import numpy as np
import pytest

from bary_comp.io.dtype import codes_to_float32, to_float32, to_uint


@pytest.mark.parametrize("dtype, top", [(np.uint8, 255), (np.uint16, 65535)])
def test_every_integer_code_normalises_to_code_over_top(dtype, top):
    codes = np.arange(top + 1, dtype=np.int64).astype(dtype).reshape(1, -1, 1)
    got = to_float32(codes)
    assert got.dtype == np.float32
    np.testing.assert_allclose(got, codes / float(top), rtol=1e-6, atol=0)


def test_float64_converts_by_value():
    x = np.array([[[0.1, -2.5, 1e30], [np.inf, 70000.0, 1 / 3]]], np.float64)
    got = to_float32(x)
    assert got.dtype == np.float32
    np.testing.assert_array_equal(got, x.astype(np.float32))


def test_uint32_ids_keep_their_values():
    ids = np.array([[[0], [7], [4_000_000]]], np.uint32)
    np.testing.assert_array_equal(to_float32(ids), np.array([[[0.0], [7.0], [4e6]]], np.float32))


@pytest.mark.parametrize("bits", [8, 16])
def test_quantisation_rounds_to_nearest_and_clips(bits):
    top = 2**bits - 1
    x = np.array([-0.5, -0.0, np.nan, 0.2, 0.5, 0.7, 1.0, 1.5, np.inf, -np.inf], np.float32)
    x = np.concatenate([x, np.random.default_rng(bits).random(54, dtype=np.float32)]).reshape(4, 8, 2)
    got = to_uint(x, bits)
    want = np.clip(np.rint(np.nan_to_num(x.astype(np.float64), nan=0.0, posinf=2.0, neginf=0.0) * top), 0, top)
    assert got.dtype == (np.uint8 if bits == 8 else np.uint16) and got.shape == x.shape
    np.testing.assert_array_equal(got, want)


def _tables(bits: int, count: int) -> list[np.ndarray]:
    codes = np.arange(2**bits, dtype=np.float64)
    # Distinct, non-monotonic tables: a channel looked up through another's table shows.
    return [np.asarray(np.sin(codes * (c + 1) * 0.01) + c, np.float32) for c in range(count)]


@pytest.mark.parametrize("bits", [8, 16])
@pytest.mark.parametrize("channels", [1, 2, 3, 4, 5])
def test_per_channel_tables_look_up_each_channel(bits, channels):
    rng = np.random.default_rng(channels)
    codes = rng.integers(0, 2**bits, (6, 7, channels)).astype(np.uint8 if bits == 8 else np.uint16)
    tables = _tables(bits, channels)
    got = codes_to_float32(codes, tables)
    want = np.stack([tables[c][codes[:, :, c]] for c in range(channels)], axis=2)
    assert got.dtype == np.float32 and got.shape == codes.shape
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("bits", [8, 16])
@pytest.mark.parametrize("channels", [1, 3, 5])
def test_one_table_for_every_channel(bits, channels):
    codes = np.random.default_rng(9).integers(0, 2**bits, (5, 4, channels)).astype(np.uint8 if bits == 8 else np.uint16)
    table = _tables(bits, 1)[0]
    np.testing.assert_array_equal(codes_to_float32(codes, table), table[codes])


@pytest.mark.parametrize("bits", [10, 12])
def test_dpx_codes_sit_in_the_top_bits_with_their_top_bits_repeated(bits):
    top = 2**bits - 1
    # Values past 1 must clip to the top code before the shift, or the shift wraps around.
    x = np.array([-0.5, np.nan, 0.0, 0.3, 0.5, 1.0, 1.2, 1.5, 40.0, np.inf], np.float32)
    x = np.concatenate([x, np.random.default_rng(bits).random(22, dtype=np.float32)]).reshape(2, 8, 2)
    got = to_uint(x, bits)
    # The product is rounded in float32, as the quantiser's multiply is (0.3 * 4095 is a tie there).
    code = np.clip(np.rint(np.nan_to_num(x, nan=0.0, posinf=2.0) * np.float32(top)), 0, top).astype(np.int64)
    want = code * 2 ** (16 - bits) + code // 2 ** (2 * bits - 16)
    assert got.dtype == np.uint16 and got.shape == x.shape
    np.testing.assert_array_equal(got, want)
    # What a truncating DPX writer keeps of each value is the nearest code.
    np.testing.assert_array_equal(got.astype(np.int64) // 2 ** (16 - bits), code)
