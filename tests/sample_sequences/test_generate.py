"""The sample-sequence generator: names, sizes, determinism, and what moves with the sun."""

import importlib.util
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

GENERATOR = Path(__file__).resolve().parents[2] / "sample_sequences" / "generate.py"
W_, H_, N, START = 64, 36, 3, 1001
SEQUENCES = ("T0", "T1", "T1_rim", "Tmid", "W", "W_rim")


def _load_generator():
    spec = importlib.util.spec_from_file_location("sample_sequences_generate", GENERATOR)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


gen = _load_generator()


def _run(out, *extra):
    args = [
        "--width",
        str(W_),
        "--height",
        str(H_),
        "--frames",
        str(N),
        "--start",
        str(START),
        "--out",
        str(out),
        "--quiet",
        *extra,
    ]
    assert gen.main(args) == 0


def _read(path):
    inp = oiio.ImageInput.open(str(path))
    assert inp is not None, oiio.geterror()
    spec = inp.spec()
    pixels = inp.read_image(spec.format)
    inp.close()
    return spec, pixels


@pytest.fixture(scope="module")
def png_set(tmp_path_factory):
    out = tmp_path_factory.mktemp("lily_png")
    _run(out)
    return out


def _names(ext):
    return [f"lily.{f:04d}.{ext}" for f in range(START, START + N)]


def test_files_names_and_sizes(png_set):
    assert sorted(p.name for p in png_set.iterdir()) == list(SEQUENCES)
    for seq in SEQUENCES:
        assert sorted(p.name for p in (png_set / seq).iterdir()) == _names("png")
        for name in _names("png"):
            spec, pixels = _read(png_set / seq / name)
            assert (spec.width, spec.height, spec.nchannels) == (W_, H_, 3)
            assert spec.format == oiio.UINT8
            assert pixels.shape == (H_, W_, 3)


def test_deterministic(png_set, tmp_path):
    _run(tmp_path)
    for seq in SEQUENCES:
        for name in _names("png"):
            assert (tmp_path / seq / name).read_bytes() == (png_set / seq / name).read_bytes()


def test_only_w_moves_with_the_sun(png_set):
    first, last = _names("png")[0], _names("png")[-1]
    w0 = _read(png_set / "W" / first)[1].astype(np.int16)
    w1 = _read(png_set / "W" / last)[1].astype(np.int16)
    assert np.abs(w1 - w0).mean() > 0.5  # shadows and glint moved
    for seq in ("T0", "T1", "T1_rim", "Tmid", "W_rim"):
        frames = [(png_set / seq / n).read_bytes() for n in _names("png")]
        assert all(f == frames[0] for f in frames)  # the paintings and the rim light do not move
    # The ink-wash painting is darker than the mid-tone painting, and that than the lit one.
    t0, tmid, t1 = (_read(png_set / seq / first)[1].astype(np.float64) for seq in ("T0", "Tmid", "T1"))
    assert t0.mean() < tmid.mean() < t1.mean()
    # The rim painting is cool: more blue than red, unlike the warm lit painting.
    rim = _read(png_set / "T1_rim" / first)[1].astype(np.float64)
    assert rim[..., 2].mean() > rim[..., 0].mean() + 10 and t1[..., 2].mean() < t1[..., 0].mean()


def test_the_rim_light_is_a_second_dimmer_light_with_bright_edges(png_set):
    """W_rim is the render of another light: low and grazing, it lights the scene less than the
    sun and sky do, but the edges facing it fully."""
    name = _names("png")[0]
    w = _read(png_set / "W" / name)[1].astype(np.float64)
    rim = _read(png_set / "W_rim" / name)[1].astype(np.float64)
    assert rim.mean() < w.mean()
    assert rim.max() >= 200  # edges facing the light
    assert np.abs(rim - w).mean() > 20


def test_exr_half_linear_and_deterministic(tmp_path):
    for out in (tmp_path / "a", tmp_path / "b"):
        assert (
            gen.main(
                ["--width", "32", "--height", "18", "--frames", "1", "--format", "exr", "--out", str(out), "--quiet"]
            )
            == 0
        )
    for seq in SEQUENCES:
        a, b = tmp_path / "a" / seq / "lily.1001.exr", tmp_path / "b" / seq / "lily.1001.exr"
        assert a.read_bytes() == b.read_bytes()
        spec, pixels = _read(a)
        assert spec.format == oiio.HALF and spec.nchannels == 3
        assert spec.get_string_attribute("compression") == "zip"
        assert np.all(np.isfinite(pixels)) and pixels.min() >= 0.0 and pixels.max() <= 1.0
