"""A file several inputs name (the lights of one multilayer W) is opened and decoded once per
frame, whole or in bands, and gives each light the pixels it gives read alone."""

from __future__ import annotations

import os
from collections import Counter

import numpy as np
import pytest

from bary_comp.io import read as read_module
from bary_comp.pipeline import banded
from bary_comp.pipeline.inputs import light_inputs
from bary_comp.pipeline.light_groups import light_group_lights
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan_for
from bary_comp.pipeline.runner import run_plan
from bary_comp.pipeline.shared_reads import SharedReads
from tests.exrfiles import stored, write_exr
from tests.pipeline.lights_refs import lights_reference

FRAMES = (1, 2, 3)
SIZE = (22, 18)  # rows, columns: bands of 4 rows do not divide it
NAMES = ("fill", "key", "rim")


def write_light_groups(root, *, tile=None, beauty=True, chains=None):
    """T0/ and T1_<name>/ float EXR sequences, and W/ holding each light's weight as a layer
    ``RGBA_<name>`` of one half EXR per frame (with a beauty layer no light reads)."""
    rng = np.random.default_rng(5)
    for f in FRAMES:
        for folder in ("T0", *(f"T1_{n}" for n in NAMES)):
            pixels = rng.uniform(0.0, 2.0, (*SIZE, 3)).astype(np.float32)
            write_exr(root / folder / f"x.{f:04d}.exr", pixels, pixel_type="float")
        layers = (["RGBA"] if beauty else []) + [f"RGBA_{n}" for n in NAMES]
        channels = [f"{layer}.{c}" for layer in layers for c in "RGB"]
        weights = rng.uniform(-0.2, 1.2, (*SIZE, len(channels))).astype(np.float32)
        write_exr(root / "W" / f"w.{f:04d}.exr", weights, channels=channels, tile=tile)
    lights = light_group_lights(str(root / "W"), "RGBA_*", str(root / "T1_{light}"), chains=chains)
    assert [x.name for x in lights] == list(NAMES)
    return light_inputs(str(root / "T0"), lights, RenderOptions())


def counting(monkeypatch):
    """Files opened and rows decoded, by path."""
    opened, rows = Counter(), Counter()
    real_open, real_rows = read_module._open, read_module.RowReader._data_rows

    def open_(path, part):
        opened[os.path.basename(path)] += 1
        return real_open(path, part)

    def data_rows(self, r0, r1):
        rows[os.path.basename(self.path)] += r1 - r0
        return real_rows(self, r0, r1)

    monkeypatch.setattr(read_module, "_open", open_)
    monkeypatch.setattr(read_module.RowReader, "_data_rows", data_rows)
    return opened, rows


def render(inputs, out, **options):
    return run_plan(make_plan_for(inputs, str(out), RenderOptions(exr_type="float", **options)))


def reference(root, frame):
    """The composite of the stored values, in float64 numpy: clamp policy, no chain."""
    w = root / "W" / f"w.{frame:04d}.exr"
    per_light = [stored(w, [f"RGBA_{n}.{c}" for c in "RGB"]) for n in NAMES]
    base = stored(root / "T0" / f"x.{frame:04d}.exr")
    paintings = [stored(root / f"T1_{n}" / f"x.{frame:04d}.exr") for n in NAMES]
    return lights_reference(base, paintings, per_light, "clamp")


@pytest.mark.parametrize("tile", [None, (8, 8)], ids=["scanlines", "tiles"])
@pytest.mark.parametrize("whole", [False, True], ids=["bands", "whole"])
def test_the_lights_of_one_w_read_it_once_per_frame(tmp_path, monkeypatch, tile, whole):
    monkeypatch.setattr(banded, "BAND_ROWS", 4)
    monkeypatch.setattr(banded, "MIN_BAND_ROWS", 4)
    if whole:
        monkeypatch.setenv(banded.WHOLE_FRAMES_ENV, "1")
    # One light's bands read a halo, the others' not.
    inputs = write_light_groups(tmp_path, tile=tile, chains={"rim": "blur=sigma_px=1"} if not whole else None)
    opened, rows = counting(monkeypatch)
    render(inputs, tmp_path / "out" / "c.####.exr", weights="clamp")
    for f in FRAMES:
        assert opened[f"w.{f:04d}.exr"] == 1, opened
        assert opened[f"x.{f:04d}.exr"] == 1 + len(NAMES)  # T0 and each painting: files of their own
        if not whole:
            assert rows[f"w.{f:04d}.exr"] == SIZE[0], rows  # every row decoded once
        if whole:  # no chain: the composite of the stored values
            np.testing.assert_allclose(stored(tmp_path / "out" / f"c.{f:04d}.exr"), reference(tmp_path, f), atol=2e-6)


@pytest.mark.cpu_levels
@pytest.mark.parametrize("whole", [False, True], ids=["bands", "whole"])
def test_shared_reads_give_the_bytes_of_lights_read_alone(tmp_path, monkeypatch, whole):
    monkeypatch.setattr(banded, "BAND_ROWS", 4)
    monkeypatch.setattr(banded, "MIN_BAND_ROWS", 4)
    if whole:
        monkeypatch.setenv(banded.WHOLE_FRAMES_ENV, "1")
    inputs = write_light_groups(tmp_path, beauty=False, chains={"key": "temporal=radius_frames=1", "rim": "blur"})
    render(inputs, tmp_path / "shared" / "c.####.exr")
    opened, _ = counting(monkeypatch)
    monkeypatch.setattr(SharedReads, "group", lambda self, label, frame: None)  # each light alone
    render(inputs, tmp_path / "alone" / "c.####.exr")
    # Each light read it (key's temporal neighbour may be read again by the other worker).
    assert opened["w.0001.exr"] >= len(NAMES)
    for f in FRAMES:
        name = f"c.{f:04d}.exr"
        assert (tmp_path / "shared" / name).read_bytes() == (tmp_path / "alone" / name).read_bytes()


def test_a_dask_worker_reads_the_w_of_its_lights_once_per_frame(tmp_path, monkeypatch):
    # What a worker runs for its chunk (pipeline/distributed.py), in this process.
    from bary_comp.pipeline.distributed import render_chunk

    inputs = write_light_groups(tmp_path, chains={"key": "temporal=radius_frames=1"})
    (tmp_path / "out").mkdir()  # the client makes the output's folder
    opened, rows = counting(monkeypatch)
    results = render_chunk(inputs, str(tmp_path / "out" / "c.####.exr"), RenderOptions(exr_type="float"), FRAMES)
    assert [frame for frame, _, _ in results] == list(FRAMES)
    for f in FRAMES:
        assert opened[f"w.{f:04d}.exr"] == 1 and rows[f"w.{f:04d}.exr"] == SIZE[0], (opened, rows)


def test_a_whole_frame_waits_for_its_group_and_is_read_alone_again(tmp_path, monkeypatch):
    from bary_comp.pipeline.plan import plan_for

    plan = plan_for(write_light_groups(tmp_path), RenderOptions())
    shared = SharedReads(plan.inputs, alpha=False)
    opened, _ = counting(monkeypatch)
    labels = [f"W:{n}" for n in NAMES]
    want = {n: stored(tmp_path / "W" / "w.0002.exr", [f"RGBA_{n}.{c}" for c in "RGB"]) for n in NAMES}
    first = shared.whole(labels[0], 2)
    np.testing.assert_array_equal(first, want[NAMES[0]].astype(np.float32))
    assert shared.whole(labels[0], 2) is None  # asked again (a temporal neighbour): read alone
    for label, name in zip(labels[1:], NAMES[1:]):
        np.testing.assert_array_equal(shared.whole(label, 2), want[name].astype(np.float32))
    assert opened["w.0002.exr"] == 1 and not shared._whole  # decoded once, then let go
    assert shared.whole("T0", 2) is None  # a file of its own
