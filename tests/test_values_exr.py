"""EXR compressions and pixel types, read and written, with a stated bound for each.

Reading: whatever a compression does to the values, a render uses exactly the values OpenEXR
decodes from the file. Writing: the composite written with each compression and type, against
the exact composite, within a bound on the largest and on the mean error relative to each value
(measured on this picture, then set a little above; the measured figures are beside them).
"""

import numpy as np
import pytest

from bary_comp.settings import ExrCompression as EXR_COMPRESSIONS
from tests.imagefiles import write_file
from tests.values_refs import blend, read_back, render, smooth, spec_of

SIZE = (64, 96)  # two DWAA blocks of 32 rows, many B44 blocks of 4 x 4


def _inputs(root, *, compression="none", pixel_type="float"):
    values = {
        "t0": smooth((*SIZE, 3), 50, low=0.0, high=4.0, noise=0.01),
        "t1": smooth((*SIZE, 3), 51, low=0.0, high=1.0, noise=0.01),
        "w": smooth((*SIZE, 3), 52, noise=0.01),
    }
    for name, v in values.items():
        write_file(
            root / f"{name}.exr", v.astype(np.float32), pixel_type=pixel_type, attrs=[("compression", compression)]
        )
    return values


@pytest.mark.parametrize("pixel_type", ["half", "float"])
@pytest.mark.parametrize("compression", EXR_COMPRESSIONS)
def test_read_uses_the_decoded_values(tmp_path, compression, pixel_type):
    _inputs(tmp_path, compression=compression, pixel_type=pixel_type)
    stored = {name: read_back(tmp_path / f"{name}.exr") for name in ("t0", "t1", "w")}
    render(
        tmp_path / "t0.exr",
        tmp_path / "t1.exr",
        tmp_path / "w.exr",
        "-o",
        tmp_path / "c.exr",
        "--exr-type",
        "float",
        "--exr-compression",
        "none",
    )
    expected = blend(stored["t0"], stored["t1"], np.clip(stored["w"], 0, 1))
    np.testing.assert_allclose(read_back(tmp_path / "c.exr"), expected, rtol=0, atol=2e-6 * 4)


_HALF = (4.9e-4, 2.2e-4)  # half's rounding: at most 2**-11 of a value; measured max 4.84e-4, mean 1.80e-4
_FLOAT = (2.5e-7, 5e-8)  # float32 as computed; measured 1.33e-7, 2.6e-8
_DWA = (0.04, 0.006)  # DCT at the default level 45, half and float alike; measured 0.0349, 0.00501
# (pixel type, compression) -> (bound on the largest, bound on the mean relative error)
BOUNDS = {
    **{("half", c): _HALF for c in ("none", "rle", "zips", "zip", "piz", "pxr24")},
    ("half", "b44"): (0.01, 0.0013),  # measured 0.00854, 0.00113
    ("half", "b44a"): (0.01, 0.0013),  # the same blocks: none of this picture's is flat
    ("half", "dwaa"): _DWA,
    ("half", "dwab"): _DWA,
    **{("float", c): _FLOAT for c in ("none", "rle", "zips", "zip", "piz", "b44", "b44a")},  # B44 packs half only
    ("float", "pxr24"): (1.6e-5, 6.5e-6),  # floats cut to 24 bits: at most 2**-16; measured 1.53e-5, 5.64e-6
    ("float", "dwaa"): _DWA,
    ("float", "dwab"): _DWA,
}


@pytest.mark.parametrize("pixel_type, compression", list(BOUNDS))
def test_written_values_within_the_bound(tmp_path, pixel_type, compression):
    v = _inputs(tmp_path)
    render(
        tmp_path / "t0.exr",
        tmp_path / "t1.exr",
        tmp_path / "w.exr",
        "-o",
        tmp_path / "c.exr",
        "--exr-type",
        pixel_type,
        "--exr-compression",
        compression,
    )
    spec = spec_of(tmp_path / "c.exr")
    assert (str(spec.format), spec.getattribute("compression")) == (pixel_type, compression)
    expected = blend(v["t0"].astype(np.float32), v["t1"].astype(np.float32), v["w"].astype(np.float32))
    relative = np.abs(read_back(tmp_path / "c.exr") - expected) / np.maximum(np.abs(expected), 1e-3)
    largest, mean = BOUNDS[(pixel_type, compression)]
    assert relative.max() <= largest and relative.mean() <= mean, (relative.max(), relative.mean())


def test_every_compression_has_a_bound():
    assert {c for _, c in BOUNDS} == set(EXR_COMPRESSIONS)
