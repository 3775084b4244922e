"""The two ways a frame goes through: whole, or in bands of rows. Same bytes."""

import os

import numpy as np
import pytest

from bary_comp.pipeline import banded as band_path
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.pipeline.runner import FrameRenderer, run_plan
from tests.imagefiles import read_file, write_file, write_sequence


def inputs(root, ext, *, alpha):
    rng = np.random.default_rng(3)
    c = 4 if alpha else 3
    for label in ("T0", "T1", "W"):
        frames = {f: rng.random((150, 40, c), dtype=np.float32) * 2 for f in (1, 2, 4)}
        if ext == "png":
            frames = {f: np.rint(np.clip(v, 0, 1) * 255).astype(np.uint8) for f, v in frames.items()}
        write_sequence(root / label, label.lower(), frames, ext=ext, attrs=[("oiio:UnassociatedAlpha", 1)])
    write_file(root / "still.exr", rng.random((150, 40, 3), dtype=np.float32))
    return [str(root / "still.exr"), str(root / "T1"), str(root / "W")]


@pytest.mark.cpu_levels
@pytest.mark.parametrize(
    "ext, out, alpha",
    [
        ("exr", "c.####.exr", True),
        ("png", "c.####.png", True),
        ("exr", "c.####.png", False),
        ("png", "c.mkv", False),
        ("exr", "c.mkv", True),
    ],
)
def test_banded_frames_equal_whole_frames(tmp_path, monkeypatch, ext, out, alpha):
    monkeypatch.setattr(band_path, "BAND_ROWS", 16)  # several bands per 150-row frame
    ins = inputs(tmp_path, ext, alpha=alpha)
    opts = RenderOptions(missing="hold")
    run_plan(make_plan(*ins, str(tmp_path / "banded" / out), opts))
    monkeypatch.setenv(band_path.WHOLE_FRAMES_ENV, "1")
    run_plan(make_plan(*ins, str(tmp_path / "whole" / out), opts))
    names = sorted(os.listdir(tmp_path / "whole"))
    assert names == sorted(os.listdir(tmp_path / "banded")) and names
    for name in names:
        if name.endswith(".mkv"):
            import av

            def frames(path):
                with av.open(str(path)) as c:
                    return [f.to_ndarray(format="rgba" if alpha else "rgb24") for f in c.decode(video=0)]

            banded, whole = frames(tmp_path / "banded" / name), frames(tmp_path / "whole" / name)
            assert len(banded) == len(whole) == 3  # frames 1, 2 and 4
            for a, b in zip(banded, whole):
                np.testing.assert_array_equal(a, b)
            if alpha:  # the alpha of the composite, not an opaque fill
                assert banded[0][..., 3].min() < 255
        else:
            assert (tmp_path / "banded" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name


def test_band_rows_follow_compression_chunks(tmp_path):
    ins = inputs(tmp_path, "exr", alpha=False)
    for label in ("T1", "W"):
        for f in (1, 2, 4):
            path = tmp_path / label / f"{label.lower()}.{f:04d}.exr"
            write_file(path, np.zeros((150, 40, 3), np.float32), attrs=[("compression", "dwab")])
    renderer = FrameRenderer(make_plan(*ins, str(tmp_path / "o" / "c.####.exr"), RenderOptions(missing="hold")))
    assert renderer.layout.rows % 256 == 0


@pytest.mark.cpu_levels
@pytest.mark.parametrize("ext", ["exr", "png"])
def test_video_without_alpha_reads_no_alpha_and_gives_the_same_planes(tmp_path, ext):
    from bary_comp.pipeline.load import InputLoader

    ins = inputs(tmp_path, ext, alpha=True)
    plan = make_plan(*ins, str(tmp_path / "o" / "c.mp4"), RenderOptions(missing="hold"))
    lean = FrameRenderer(plan)
    assert plan.has_alpha and not lean.has_alpha
    assert lean.loaders["T1"].load(2).pixels.shape[2] == 3
    full = FrameRenderer(plan, {k: InputLoader(p, plan.width, plan.height) for k, p in plan.inputs.items()})
    assert full.loaders["T1"].load(2).pixels.shape[2] == 4
    for frame in (1, 2, 4):
        for a, b in zip(lean(frame).planes, full(frame).planes):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    "out, chain, jobs, extra",
    [
        ("c.####.exr", None, 0, 1),  # banded image files: one worker more than cores
        ("c.####.exr", "blur=sigma_px=2", 0, 0),  # bands with a halo: one per core
        ("c.mkv", None, 0, 0),  # video: the encoder has its own threads
        ("c.####.exr", None, 5, None),  # --jobs wins
    ],
)
def test_default_workers(tmp_path, monkeypatch, out, chain, jobs, extra):
    from bary_comp.pipeline.runner import _workers

    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    ins = inputs(tmp_path, "exr", alpha=False)
    plan = make_plan(*ins, str(tmp_path / "o" / out), RenderOptions(missing="hold", chain=chain, jobs=jobs))
    assert _workers(plan, FrameRenderer(plan)) == (jobs if extra is None else 4 + extra)


@pytest.mark.cpu_levels
@pytest.mark.parametrize(
    "chain, in_bands",
    [
        ("hue=shift_deg=40,saturation=factor=1.6,levels=in_black=0.1,gamma=gamma=1.4,invert", True),
        ("vivid", True),
        ("greenish,blur=sigma_px=2", True),
        ("temporal=radius_frames=1", True),
        ("blur=kind=bilateral", False),
    ],
)
@pytest.mark.parametrize("out", ["c.####.exr", "c.####.png"])
def test_chains_stream_in_bands_with_the_same_result(tmp_path, monkeypatch, chain, in_bands, out):
    monkeypatch.setattr(band_path, "BAND_ROWS", 16)  # several bands per 150-row frame
    ins = inputs(tmp_path, "exr", alpha=True)
    opts = RenderOptions(missing="hold", chain=chain)
    plan = make_plan(*ins, str(tmp_path / "banded" / out), opts)
    renderer = FrameRenderer(plan)
    assert renderer.streams_in_bands() is in_bands and renderer.layout.rows < 150
    run_plan(plan)
    monkeypatch.setenv(band_path.WHOLE_FRAMES_ENV, "1")
    run_plan(make_plan(*ins, str(tmp_path / "whole" / out), opts))
    names = sorted(os.listdir(tmp_path / "whole"))
    assert names == sorted(os.listdir(tmp_path / "banded")) and len(names) == 3
    for name in names:
        assert (tmp_path / "banded" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name


def test_a_banded_render_matches_numpy(tmp_path, monkeypatch):
    # The anchor beside the equivalence tests above: bands of 16 rows, checked against an
    # independent computation of the pointwise chain and the blend, not only against the
    # whole-frame path.
    from tests.filters import references as ref

    monkeypatch.setattr(band_path, "BAND_ROWS", 16)
    rng = np.random.default_rng(31)
    values = {
        "T0": rng.random((150, 40, 3), dtype=np.float32) * 2,
        "T1": rng.random((150, 40, 3), dtype=np.float32) * 2,
        "W": rng.random((150, 40, 3), dtype=np.float32) * 1.2 - 0.1,
    }
    for label, v in values.items():
        write_sequence(tmp_path / label, label.lower(), {1: v}, ext="exr", pixel_type="float")
    chain = "hue=shift_deg=40,saturation=factor=1.6,levels=in_black=0.1,gamma=gamma=1.4,invert"
    plan = make_plan(
        *(str(tmp_path / k) for k in ("T0", "T1", "W")),
        str(tmp_path / "o" / "c.####.exr"),
        RenderOptions(chain=chain, exr_type="float"),
    )
    renderer = FrameRenderer(plan)
    assert renderer.streams_in_bands() and renderer.layout.rows < 150
    run_plan(plan)
    w = ref.saturation_oklch(ref.hue_oklch(values["W"].astype(np.float64), 40.0), 1.6)
    w = ref.srgb_decode(ref.gamma(ref.levels(ref.srgb_encode(w), in_black=0.1), 1.4))
    want = ref.blend(values["T0"], values["T1"], 1.0 - w)
    got = read_file(tmp_path / "o" / "c.0001.exr")
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-5)
