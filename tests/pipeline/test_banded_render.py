"""W filters in bands through the renderer: every filter kind, band edges, frame edges, odd sizes.

Each case renders the same frames twice, in bands (8 rows, halos as large as the chain
declares, temporal groups of two frames) and whole (``BARY_COMP_WHOLE_FRAMES``), to float EXR,
and compares the stored composites. The tolerances are those of docs/filters-in-bands.md on
W (0: bit-identical); T0 and T1 lie in [0, 1), so the composite differs by less than W does.
The frames rendered (2-4) are a chunk of a five-frame sequence, so temporal neighbours outside
the render and outside a group are read too.
"""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp import filters as F
from bary_comp.lookdev.inspect import format_report, inspect_inputs
from bary_comp.pipeline import banded
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.pipeline.runner import FrameRenderer, run_plan
from tests.imagefiles import read_file, write_sequence

H, W = 53, 37  # odd, several 8-row bands, the last one short
SEQUENCE = (1, 2, 3, 4, 5)
RENDERED = (2, 3, 4)

#: (chain, largest difference on the composite); 0 is bit-identical.
CASES = [
    ("hue=shift_deg=40", 0),  # OkLCh through cv2.transform, row by row at one vector phase
    ("saturation=factor=1.4:space=hsv,levels=in_black=0.1,gamma=gamma=1.3,contrast,invert,clamp", 0),
    ("posterize=bands=4,ramp", 0),
    ("blur=sigma_px=0.7", 0),
    ("blur=sigma_px=3", 0),  # halo 12: more than a band
    ("blur=sigma_px=2:kind=box", 1e-6),
    ("blur=sigma_px=2:kind=median", 0),
    ("blur=sigma_px=4:kind=median", 0),  # the 8-bit median
    ("blur=sigma_px=2:kind=guided", 1e-6),
    ("blur=sigma_px=3:kind=guided:guide=t1", 1e-6),  # guide rows read with the halo
    ("darken_edges=strength=1:width_px=3", 0),
    ("dither", 0),
    ("dither=method=blue-noise:dot_px=5", 0),
    ("dither=method=random:dot_px=3:seed=7", 0),
    ("dither=method=random:dot_px=16:levels=3", 0),  # cells larger than a band
    ("halftone", 0),
    ("halftone=shape=line:motion=boil", 0),
    ("grain", 0),
    ("grain=motion=boil:boil_frames=2", 0),
    ("paper", 0),
    ("granulate", 0),
    ("temporal", 0),
    ("temporal=kind=median:radius_frames=1", 0),
    ("blur=sigma_px=1.5,temporal=radius_frames=1,dither=dot_px=3", 0),  # halos on both sides
    ("temporal=radius_frames=1,temporal=kind=box:radius_frames=1", 0),  # a window of windows
    ("saturation=factor=1.3,dither=method=blue-noise:levels=2:dot_px=4", 0),  # --preset pointillist
]

#: Chains that need whole frames, and the filter named for it.
WHOLE = [
    ("blur=sigma_px=2:kind=bilateral", "blur"),
    ("blur=sigma_px=1,dither=method=floyd-steinberg", "dither"),
    ("temporal=motion=flow", "temporal"),
    ("grain=motion=flow", "grain"),
    ("regions=guide=w:regions=20", "regions"),
    ("denoise=method=bilateral", "denoise"),
    ("blur=sigma_px=12", "blur"),  # its band form's halo is most of a 53-row frame
]


def make_inputs(root, height: int = H, width: int = W) -> list[str]:
    rng = np.random.default_rng(11)
    for label in ("T0", "T1", "W"):
        frames = {}
        for f in SEQUENCE:
            if label == "W":
                v = rng.uniform(-0.05, 1.05, (height, width, 3)).astype(np.float32)
                v[10:20, 5:25] = 0.4  # a flat wash with edges, for the edge-aware filters
            else:
                v = rng.random((height, width, 3), dtype=np.float32)
            frames[f] = v
        write_sequence(root / label, label.lower(), frames, ext="exr", pixel_type="float")
    return [str(root / label) for label in ("T0", "T1", "W")]


def render(ins, out, chain, monkeypatch, *, whole: bool, frames=RENDERED, group: int = 2):
    monkeypatch.setattr(banded, "BAND_ROWS", 8)
    monkeypatch.setattr(banded, "HALO_FACTOR", 1)
    monkeypatch.setattr(banded, "GROUP_FRAMES", group)
    if whole:
        monkeypatch.setenv(banded.WHOLE_FRAMES_ENV, "1")
    else:
        monkeypatch.delenv(banded.WHOLE_FRAMES_ENV, raising=False)
    plan = make_plan(*ins, str(out / "c.####.exr"), RenderOptions(chain=chain, frames=frames, exr_type="float"))
    renderer = FrameRenderer(plan)
    assert renderer.streams_in_bands() is not whole
    run_plan(plan)
    return renderer


@pytest.mark.cpu_levels
@pytest.mark.parametrize("chain, tol", CASES)
def test_bands_equal_whole_frames(tmp_path, monkeypatch, chain, tol):
    ins = make_inputs(tmp_path)
    renderer = render(ins, tmp_path / "bands", chain, monkeypatch, whole=False)
    assert renderer.layout.rows < H and renderer.layout.halo == F.parse(chain).footprint(H, W).rows
    render(ins, tmp_path / "whole", chain, monkeypatch, whole=True)
    for f in RENDERED:
        got, want = (read_file(tmp_path / d / f"c.{f:04d}.exr") for d in ("bands", "whole"))
        if tol == 0:
            np.testing.assert_array_equal(got, want)
        else:
            assert np.abs(got - want).max() <= tol


@pytest.mark.cpu_levels
def test_a_large_gaussian_in_bands(tmp_path, monkeypatch):
    # Above 10 px the whole frame is blurred in the DCT domain and a band by the kernel
    # truncated at 6 sigma: within 3e-6 (docs/filters-in-bands.md). 301 rows hold its halo.
    ins = make_inputs(tmp_path, height=301, width=19)
    chain = "blur=sigma_px=10.5"
    render(ins, tmp_path / "bands", chain, monkeypatch, whole=False, frames=(3,))
    render(ins, tmp_path / "whole", chain, monkeypatch, whole=True, frames=(3,))
    got, want = (read_file(tmp_path / d / "c.0003.exr") for d in ("bands", "whole"))
    assert 0 < np.abs(got - want).max() <= 3e-6


@pytest.mark.cpu_levels
@pytest.mark.parametrize("chain", ["temporal", "blur=sigma_px=1.5,temporal=radius_frames=1"])
def test_temporal_bands_do_not_depend_on_groups_or_chunks(tmp_path, monkeypatch, chain):
    # Farm chunks and --resume render a part of the frames; groups cut the frames elsewhere.
    ins = make_inputs(tmp_path)
    render(ins, tmp_path / "all", chain, monkeypatch, whole=False, frames=SEQUENCE, group=3)
    render(ins, tmp_path / "parts", chain, monkeypatch, whole=False, frames=(1, 2), group=1)
    render(ins, tmp_path / "parts", chain, monkeypatch, whole=False, frames=(3, 4, 5), group=8)
    for f in SEQUENCE:
        name = f"c.{f:04d}.exr"
        assert (tmp_path / "all" / name).read_bytes() == (tmp_path / "parts" / name).read_bytes(), name


@pytest.mark.parametrize("chain, by", WHOLE)
def test_whole_frame_filters_say_so_and_inspect_names_them(tmp_path, monkeypatch, chain, by):
    ins = make_inputs(tmp_path)
    monkeypatch.delenv(banded.WHOLE_FRAMES_ENV, raising=False)
    plan = make_plan(*ins, str(tmp_path / "o" / "c.####.exr"), RenderOptions(chain=chain))
    renderer = FrameRenderer(plan)
    assert not renderer.streams_in_bands()
    assert renderer.whole_frame_reason is not None and renderer.whole_frame_reason.startswith(f"{by}: ")
    report = inspect_inputs(*ins, RenderOptions(chain=chain), output=str(tmp_path / "o" / "c.####.exr"))
    assert f"W whole ({by}: " in format_report(report) and "T0, T1 and the blend in bands of" in format_report(report)


def test_inspect_names_the_bands(tmp_path, monkeypatch):
    ins = make_inputs(tmp_path)
    monkeypatch.delenv(banded.WHOLE_FRAMES_ENV, raising=False)
    report = inspect_inputs(*ins, RenderOptions(chain="blur=sigma_px=3"), output=str(tmp_path / "o" / "c.####.exr"))
    assert f"in bands of {banded.BAND_ROWS} rows, reading 12 rows above and below" in format_report(report)


def test_bands_are_short_where_the_halo_is_read_only():
    # The large Gaussian reads its halo without filtering it: its bands keep the pixel budget
    # at any width, so memory does not grow with the picture; other halos make bands 4 high.
    soft = banded.BandLayout.of([F.parse("blur=sigma_px=12")], 4320, 7680)
    assert (soft.rows, soft.halo) == (banded.BAND_PIXELS // 7680, 72)
    chained = banded.BandLayout.of([F.parse("blur=sigma_px=12,levels=gamma=2")], 4320, 7680)
    assert chained.rows == banded.HALO_FACTOR * 72
    two = banded.BandLayout.of([F.parse("blur=sigma_px=12"), F.parse("blur=sigma_px=2")], 4320, 7680)
    assert two.rows == banded.HALO_FACTOR * 72


def test_temporal_groups_cover_the_frames_in_order_one_per_worker_at_least():
    layout = banded.BandLayout(rows=64, halo=0, radius=2, blend_rows=64)
    frames = list(range(1001, 1021))
    for video, most in ((False, banded.GROUP_FRAMES), (True, banded.GROUP_FRAMES_VIDEO)):
        groups = layout.groups(frames, 2, video=video)
        assert [f for g in groups for f in g] == frames
        assert max(map(len, groups)) == most
    assert [len(g) for g in layout.groups(frames[:6], 2)] == [3, 3]  # both workers busy
    assert layout.groups(frames[:3], 2) == [(1001, 1002), (1003,)]
    spatial = banded.BandLayout(rows=64, halo=8, radius=0, blend_rows=64)
    assert spatial.groups(frames[:3], 2) == [(1001,), (1002,), (1003,)]


@pytest.mark.cpu_levels
@pytest.mark.parametrize("chain, by", WHOLE)
@pytest.mark.parametrize("out", ["c.####.exr", "c.####.png", "c.mkv"])
def test_a_whole_frame_chain_makes_w_whole_and_nothing_else(tmp_path, monkeypatch, chain, by, out):
    # T0, T1 and the blend go in bands; the bytes are those of every frame whole.
    from collections import Counter

    from bary_comp.pipeline.load import InputLoader

    ins = make_inputs(tmp_path)
    monkeypatch.setattr(banded, "BAND_ROWS", 8)
    monkeypatch.delenv(banded.WHOLE_FRAMES_ENV, raising=False)
    loaded: Counter = Counter()
    load = InputLoader.load

    def counted(self, frame):
        loaded[self.plan.label] += 1
        return load(self, frame)

    monkeypatch.setattr(InputLoader, "load", counted)
    opts = RenderOptions(chain=chain, frames=RENDERED, exr_type="float")
    plan = make_plan(*ins, str(tmp_path / "mixed" / out), opts)
    renderer = FrameRenderer(plan)
    assert renderer.whole_labels == {"W"} and renderer.layout.rows < H
    run_plan(plan)
    assert set(loaded) == {"W"}, loaded  # only W was decoded whole
    monkeypatch.setenv(banded.WHOLE_FRAMES_ENV, "1")
    run_plan(make_plan(*ins, str(tmp_path / "whole" / out), opts))
    names = sorted(p.name for p in (tmp_path / "whole").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "mixed").iterdir()) and names
    for name in names:
        if name.endswith(".mkv"):  # the container has a random segment id: its frames, then
            import av

            def frames(path):
                with av.open(str(path)) as c:
                    return [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]

            mixed, whole = frames(tmp_path / "mixed" / name), frames(tmp_path / "whole" / name)
            assert len(mixed) == len(whole) == len(RENDERED)
            for a, b in zip(mixed, whole):
                np.testing.assert_array_equal(a, b)
            continue
        assert (tmp_path / "mixed" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name
