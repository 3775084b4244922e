"""The output sinks on their own: a composite given in bands of rows, or whole, to a file or a
video frame's planes. References are numpy on the values given (half rounding, the sRGB
curve, BT.709 limited-range luma), never the sinks' own encoders."""

from __future__ import annotations

import os

import numpy as np
import pytest

from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.pipeline.sinks import ImageFileSink, VideoCodeSink, VideoPlaneSink, open_sink
from tests.imagefiles import read_file, srgb_encode, write_sequence

ROWS = 5  # bands of 5 rows: the last band of a 24-row frame is short


def output_plan(tmp_path, out: str, *, height=24, width=18, alpha=True):
    rng = np.random.default_rng(2)
    for label in ("T0", "T1", "W"):
        v = rng.random((height, width, 4 if alpha else 3), dtype=np.float32)
        write_sequence(tmp_path / label, label.lower(), {1: v}, ext="exr", attrs=[("oiio:UnassociatedAlpha", 1)])
    plan = make_plan(*(str(tmp_path / k) for k in ("T0", "T1", "W")), str(tmp_path / "o" / out), RenderOptions())
    os.makedirs(tmp_path / "o", exist_ok=True)
    return plan


def composite(height=24, width=18, alpha=True, seed=5) -> dict:
    rng = np.random.default_rng(seed)
    result = rng.uniform(0, 1, (height, width, 4 if alpha else 3)).astype(np.float32)
    return {"composite": result[:, :, :3], "alpha": result[:, :, 3:] if alpha else None, "result": result}


def in_bands(band: dict, rows: int = ROWS):
    for y0 in range(0, band["result"].shape[0], rows):
        y1 = y0 + rows
        yield y0, {k: (None if v is None else v[y0:y1]) for k, v in band.items()}


def sink_for(plan, frame=1):
    # What the renderer passes: the output plan, the channels and the pixel format.
    has_alpha = plan.output.codec.keeps_alpha(plan.has_alpha) if plan.output.codec else plan.has_alpha
    pix_fmt = plan.output.codec.pixel_format(plan.has_alpha) if plan.output.codec else None
    names = plan.colour_names + (("A",) if has_alpha and not plan.output.is_video else ())
    return open_sink(
        plan.output,
        frame,
        plan.width,
        plan.height,
        names=names,
        metadata=(),
        pix_fmt=pix_fmt,
        has_alpha=has_alpha,
    )


@pytest.mark.cpu_levels
def test_an_exr_written_in_bands_holds_the_half_values(tmp_path):
    plan = output_plan(tmp_path, "c.####.exr")
    band = composite()
    sink = sink_for(plan)
    assert isinstance(sink, ImageFileSink)
    for y0, rows in in_bands(band):
        sink.write(y0, rows)
    assert not (tmp_path / "o" / "c.0001.exr").exists()  # renamed into place on close only
    assert sink.close() is None
    assert os.listdir(tmp_path / "o") == ["c.0001.exr"]
    np.testing.assert_array_equal(read_file(tmp_path / "o" / "c.0001.exr"), band["result"].astype(np.float16))


@pytest.mark.cpu_levels
def test_a_png_in_bands_equals_the_png_written_whole(tmp_path):
    plan = output_plan(tmp_path, "c.####.png", alpha=False)  # (reading associates alpha)
    band = composite(alpha=False)
    sink = sink_for(plan, 1)
    for y0, rows in in_bands(band):
        sink.write(y0, rows)
    sink.close()
    whole = sink_for(plan, 2)
    whole.write(0, band)
    whole.close()
    banded, once = (tmp_path / "o" / "c.0001.png").read_bytes(), (tmp_path / "o" / "c.0002.png").read_bytes()
    assert banded == once
    got = read_file(tmp_path / "o" / "c.0001.png")
    want = srgb_encode(band["composite"].astype(np.float64)) * 255.0
    assert np.abs(got.astype(np.float64) - want).max() <= 0.5 + 1e-3


def test_an_aborted_image_leaves_nothing(tmp_path):
    plan = output_plan(tmp_path, "c.####.exr")
    sink = sink_for(plan)
    sink.write(0, next(in_bands(composite()))[1])
    sink.abort()
    assert os.listdir(tmp_path / "o") == []
    with pytest.raises(AssertionError):
        sink.write(ROWS, next(in_bands(composite()))[1])


@pytest.mark.cpu_levels
def test_an_8_bit_video_frame_in_bands_gives_the_planes_of_the_whole_frame(tmp_path):
    plan = output_plan(tmp_path, "c.mp4", alpha=False)
    band = composite(alpha=False)
    sink = sink_for(plan)
    assert isinstance(sink, VideoCodeSink)
    for y0, rows in in_bands(band):
        sink.write(y0, rows)
    planes = sink.close()
    whole = sink_for(plan)
    whole.write(0, band)
    for a, b in zip(planes, whole.close()):
        np.testing.assert_array_equal(a, b)
    # Y' of BT.709 limited range from the 8-bit sRGB codes of the colour.
    codes = np.rint(srgb_encode(band["composite"].astype(np.float64)) * 255.0)
    luma = 16.0 + (219.0 / 255.0) * (codes @ np.array([0.2126, 0.7152, 0.0722]))
    assert planes[0].shape == (24, 18)
    assert np.abs(planes[0].astype(np.float64) - luma).max() <= 1.0


def test_a_10_bit_video_frame_gathers_bands_and_takes_a_whole_frame_as_it_is(tmp_path):
    plan = output_plan(tmp_path, "c.mov", alpha=False)
    band = composite(alpha=False)
    sink = sink_for(plan)
    assert isinstance(sink, VideoPlaneSink)
    for y0, rows in in_bands(band):
        sink.write(y0, rows)
    planes = sink.close()
    whole = sink_for(plan)
    whole.write(0, band)
    whole_planes = whole.close()
    assert [p.dtype for p in planes] == [np.uint16] * 3
    for a, b in zip(planes, whole_planes):
        np.testing.assert_array_equal(a, b)
    codes = srgb_encode(band["composite"].astype(np.float64))
    luma = 64.0 + 876.0 * (codes @ np.array([0.2126, 0.7152, 0.0722]))
    assert np.abs(planes[0].astype(np.float64) - luma).max() <= 1.0
