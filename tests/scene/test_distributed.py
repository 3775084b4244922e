"""The scene stage's renders on Dask: frame ranges of each request rendered by workers into the
shared cache, laid out by the client."""

from __future__ import annotations

import os

import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import RENDER
from bary_comp.cli.scene import scene_app
from bary_comp.scene.distributed import split
from bary_comp.scene.request import PassSpec
from bary_comp.scene.stage import RenderGroup

pytestmark = pytest.mark.usefixtures("private_cache")


def test_a_request_is_cut_into_ranges_of_consecutive_frames():
    w, t0 = PassSpec("W", "weight").entry(), PassSpec("T0", "painting", painting="T0").entry()
    request = {"frames": [1, 2, 3, 4, 5], "passes": [{**w, "frames": [1, 2, 3, 4, 5]}, {**t0, "frames": [1]}]}
    keys = {("W", f): f"k{f}" for f in range(1, 6)} | {("T0", 1): "t"}
    parts = split(RenderGroup(request, keys), 2)
    assert [p.request["frames"] for p in parts] == [[1, 2, 3], [4, 5]]
    assert [[(e["name"], e["frames"]) for e in p.request["passes"]] for p in parts] == [
        [("W", [1, 2, 3]), ("T0", [1])],
        [("W", [4, 5])],
    ]
    assert parts[1].keys == {("W", 4): "k4", ("W", 5): "k5"}
    assert [p.request["frames"] for p in split(RenderGroup(request, keys), 9)] == [[1], [2], [3], [4], [5]]


@pytest.mark.slow
def test_dask_workers_render_the_ranges(tmp_path, fake_blender, fake_scene, paintings):
    pytest.importorskip("dask.distributed")
    scene = fake_scene(frame_end=6, geometry={str(f): f"g{f}" for f in range(1, 7)})
    t0, t1 = paintings
    args = [scene, "--t0-painting", t0, "--t1-painting", t1, "--blender-python", fake_blender.path]
    result = CliRunner().invoke(
        scene_app(RENDER), ["scene", *map(str, args), "--passes", str(tmp_path / "p"), "--dask", "-j", "2", "-q"]
    )
    assert result.exit_code == 0, result.output
    for name in ("T0", "T1", "W"):
        assert sorted(os.listdir(tmp_path / "p" / name)) == [f"{name}.000{f}.exr" for f in range(1, 7)]
    assert sorted(fake_blender.rendered()) == sorted((n, f) for n in ("T0", "T1", "W") for f in range(1, 7))
