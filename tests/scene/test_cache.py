"""The cache's keys: each pass's frames keyed by what they depend on, and nothing else."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from bary_comp.objects import ObjectSettings
from bary_comp.recipe.scene_model import SceneOptions
from bary_comp.scene.cache import Cache, frame_keys, place_file
from bary_comp.scene.request import plan_job, read_painting
from bary_comp.settings import Projection, SceneLights
from tests.imagefiles import write_file
from tests.scene.descriptions import description

pytestmark = pytest.mark.usefixtures("private_cache")


@pytest.fixture
def painted(tmp_path):
    t0 = write_file(tmp_path / "t0.png", np.full((36, 64, 3), 40, np.uint8))
    t1 = write_file(tmp_path / "t1.png", np.full((36, 64, 3), 200, np.uint8))
    return {"T0": read_painting("T0", str(t0), None, "x"), "T1": read_painting("T1", str(t1), None, "x")}


def keys_of(painted, options=None, **kw):
    options = options or SceneOptions(scene="s.blend", lights=SceneLights.separate)
    d = kw.pop("description", None) or description()
    return frame_keys(plan_job(options, d, paintings=kw.pop("paintings", painted), **kw))


def changed(a: dict, b: dict) -> set[str]:
    """The passes whose key changed at some frame."""
    assert a.keys() == b.keys()
    return {name for (name, _), key in a.items() if b[(name, _)] != key}


ALL = {"T0", "T1", "W", "W_key_light", "W_rim", "W_world"}
W_PASSES = {"W", "W_key_light", "W_rim", "W_world"}


def test_the_same_job_gives_the_same_keys_and_every_frame_is_keyed(painted):
    a, b = keys_of(painted), keys_of(painted)
    assert a == b and len(a) == len(ALL) * 3
    assert len(set(a.values())) == len(a)  # every frame's digests differ here: no two frames alike


def test_a_light_change_changes_only_the_w_keys(painted):
    moved = description(
        digests={"geometry": {"1": "g1", "2": "g2", "3": "g3"}, "lighting": {"1": "l1", "2": "X", "3": "l3"}}
    )
    assert changed(keys_of(painted), keys_of(painted, description=moved)) == W_PASSES
    diff = {k for k, v in keys_of(painted).items() if keys_of(painted, description=moved)[k] != v}
    assert {f for _, f in diff} == {2}


def test_a_geometry_change_changes_every_key(painted):
    moved = description(
        digests={"geometry": {"1": "g1", "2": "X", "3": "g3"}, "lighting": {"1": "l1", "2": "l2", "3": "l3"}}
    )
    assert changed(keys_of(painted), keys_of(painted, description=moved)) == ALL


def test_a_look_change_changes_no_key(painted):
    """The composite's settings are not the stage's: the keys are made without them."""
    import inspect

    assert "options" not in inspect.signature(frame_keys).parameters  # the job alone, no RenderOptions
    base = SceneOptions(scene="s.blend", lights=SceneLights.separate)
    assert keys_of(painted, base) == keys_of(painted, SceneOptions(scene="s.blend", lights="separate", threads=3))


def test_w_colour_changes_only_w_and_k_s_changes_every_pass(painted):
    base = keys_of(painted)
    colour = keys_of(painted, cli_objects={"Ball": ObjectSettings(colour=(0.5, 0.5, 0.5))})
    mirror = keys_of(painted, cli_objects={"Ball": ObjectSettings(reflection=0.9)})
    assert changed(base, colour) == W_PASSES
    assert changed(base, mirror) == ALL


def test_a_paintings_bytes_change_only_its_pass(painted, tmp_path):
    other = write_file(tmp_path / "t1b.png", np.full((36, 64, 3), 201, np.uint8))
    repainted = {**painted, "T1": read_painting("T1", str(other), None, "x")}
    assert changed(keys_of(painted), keys_of(painted, paintings=repainted)) == {"T1"}
    same_bytes = tmp_path / "copy.png"
    same_bytes.write_bytes(Path(painted["T1"].path).read_bytes())
    copied = {**painted, "T1": read_painting("T1", str(same_bytes), None, "x")}
    assert changed(keys_of(painted), keys_of(painted, paintings=copied)) == set()


def test_samples_key_their_own_pass(painted):
    base = SceneOptions(scene="s.blend", lights=SceneLights.separate)
    assert (
        changed(keys_of(painted, base), keys_of(painted, SceneOptions(**{**vars(base), "w_samples": 64}))) == W_PASSES
    )
    assert changed(keys_of(painted, base), keys_of(painted, SceneOptions(**{**vars(base), "t0_samples": 4}))) == {"T0"}
    assert changed(keys_of(painted, base), keys_of(painted, SceneOptions(**{**vars(base), "samples": 4}))) == ALL


def test_still_frames_share_a_key_unless_the_seed_moves(painted):
    still = description(
        digests={"geometry": {str(f): "g" for f in (1, 2, 3)}, "lighting": {str(f): "l" for f in (1, 2, 3)}}
    )
    keys = keys_of(painted, description=still)
    assert len({keys[("T0", f)] for f in (1, 2, 3)}) == 1 and len({keys[("W", f)] for f in (1, 2, 3)}) == 1
    moving = SceneOptions(scene="s.blend", lights=SceneLights.separate, animated_seed=True)
    keys = keys_of(painted, moving, description=still)
    assert len({keys[("T0", f)] for f in (1, 2, 3)}) == 3


def test_a_sticky_projection_keys_on_the_frame_it_projects_from(painted):
    sticky = SceneOptions(scene="s.blend", projection=Projection.sticky, projection_frame=1)
    moved = description(
        digests={"geometry": {"1": "X", "2": "g2", "3": "g3"}, "lighting": {"1": "l1", "2": "l2", "3": "l3"}}
    )
    a, b = keys_of(painted, sticky), keys_of(painted, sticky, description=moved)
    assert {k for k in a if a[k] != b[k]} == {
        ("T0", 1),
        ("T1", 1),
        ("W", 1),
        ("T0", 2),
        ("T1", 2),
        ("T0", 3),
        ("T1", 3),
    }


def test_blender_version_keys_every_frame(painted):
    assert changed(keys_of(painted), keys_of(painted, description=description(blender="3.4.1"))) == ALL


def test_frames_are_placed_by_a_hard_link_never_half_written(tmp_path):
    cache = Cache(tmp_path / "cache")
    source = tmp_path / "cache" / "x.exr"
    source.write_bytes(b"frame")
    key = "ab" * 32
    kept = cache.adopt(source, key)
    assert kept == cache.frame(key) and cache.has(key) and not source.exists()
    dest = tmp_path / "passes" / "T0" / "T0.0001.exr"
    place_file(kept, dest)
    assert os.path.samefile(kept, dest) and dest.read_bytes() == b"frame"
    assert [p.name for p in dest.parent.iterdir()] == ["T0.0001.exr"]  # no temporary folder left


def test_a_killed_runs_staging_folder_is_removed_by_the_next_run_on_its_machine(tmp_path):
    import socket

    root = tmp_path / "cache"
    here, there = root / "staging" / socket.gethostname(), root / "staging" / "another-node"
    for machine in (here, there):
        stale = machine / ".bctmp-999999999-0"  # a process id no process here has
        (stale / "render" / "W").mkdir(parents=True)
        (stale / "render" / "W" / ".W.0001.tmp.exr").write_bytes(b"half")
    Cache(root)
    assert not (here / ".bctmp-999999999-0").exists()
    assert (there / ".bctmp-999999999-0").exists()  # another node's, maybe rendering now
