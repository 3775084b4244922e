"""``bary-comp scene MASKS``: masks in, the proxy built and rendered on Blender 3.4, passes and the
composite out; the light rig's sun against the cosine law per frame; ``motion=ripple`` moving a
mirror's reflection; bad masks refused before anything is written."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import RENDER
from bary_comp.cli.scene import scene_app
from bary_comp.proxy.gltf import glb_json
from tests.imagefiles import read_file, write_file

pytestmark = pytest.mark.usefixtures("private_cache")

APP = scene_app(RENDER)
H, W = 36, 64
HORIZON = 20  # the water's first row


def run(*args):
    result = CliRunner().invoke(APP, ["scene", *map(str, args)])
    assert "Traceback" not in (result.output or ""), result.output
    return result


@pytest.fixture
def pond(tmp_path):
    """``make(stone=True)``: a folder of masks (water below row 20, a stone disc standing on it)
    and the two paintings, 64x36."""

    def make(stone: bool = True, name: str = "masks"):
        folder = tmp_path / name
        folder.mkdir()
        yy, xx = np.mgrid[:H, :W]
        write_file(folder / "water.png", ((yy >= HORIZON) * 255).astype(np.uint8))
        if stone:
            write_file(folder / "stone.png", ((((xx - 32) ** 2 + (yy - 16) ** 2) < 64) * 255).astype(np.uint8))
        rng = np.random.default_rng(22)
        t0 = write_file(tmp_path / "shadow.png", (rng.random((H, W, 3)) * 120).astype(np.uint8))
        t1 = write_file(tmp_path / "lit.png", (100 + rng.random((H, W, 3)) * 150).astype(np.uint8))
        return folder, t0, t1

    return make


@pytest.fixture(params=["3.4", "5.0"])
def either_blender(request):
    """Both Blenders, as ``--blender PATH`` (Debian's 3.4) or ``--blender-python PATH`` (the 5.0 wheel)."""
    if request.param == "3.4":
        return ("--blender", request.getfixturevalue("blender_executable"))
    return ("--blender-python", request.getfixturevalue("bpy_python"))


def scene_args(blender, masks, t0, t1, *more):
    blender = ("--blender", blender) if isinstance(blender, str) else blender
    return (masks, "--t0-painting", t0, "--t1-painting", t1, *blender, "--samples", 4, *more)


def frames_of(folder, name, frames):
    return [read_file(folder / name / f"{name}.{f:04d}.exr")[..., :3].astype(np.float64) for f in frames]


def test_masks_in_passes_and_composite_out(tmp_path, pond, either_blender):
    masks, t0, t1 = pond()
    passes, comp = tmp_path / "passes", tmp_path / "comp"
    shape = ("--order", "stone,water", "--object", "water:shape=ground:reflection=0.6")
    r = run(
        *scene_args(either_blender, masks, t0, t1, "--frames", "1-2", "--passes", passes),
        *shape,
        *("-o", comp / "c.####.exr"),
    )
    assert r.exit_code == 0, r.output
    glb = glb_json((passes / "masks.glb").read_bytes())  # the proxy, its scene keys in the extras
    extras = {n["name"]: n.get("extras", {}) for n in glb["nodes"]}
    assert extras["water"]["bary_shape"] == "ground" and extras["water"]["bary_reflection"] == 0.6
    for frame in (1, 2):
        t0_, t1_, w = (frames_of(passes, name, [frame])[0] for name in ("T0", "T1", "W"))
        assert t0_.shape == (H, W, 3)  # the proxy's resolution, the masks'
        w = np.clip(w, 0.0, 1.0)  # the composite's --clamp-w, its default
        expected = t1_ * w + t0_ * (1 - w)
        np.testing.assert_allclose(read_file(comp / f"c.{frame:04d}.exr")[..., :3], expected, atol=2e-3, rtol=2e-3)
    # the stone is lit by the rig's sun (a proxy has no light of its own), the sky behind it is not
    w = frames_of(passes, "W", [1])[0]
    assert w[16, 32].mean() > 0.2 and w[2, 4].max() == 0.0
    # the same again to a video: the passes come from the cache, nothing renders
    r = run(*scene_args(either_blender, masks, t0, t1, "--frames", "1-2", *shape, "-o", tmp_path / "out.mp4"))
    assert r.exit_code == 0, r.output
    assert (tmp_path / "out.mp4").stat().st_size > 0 and "0 rendered" in r.output


def sun_elevation_deg(frame: int, first: int, last: int) -> float:
    """docs/scene-protocol.md's arc: 20 degrees at both ends, 60 halfway, a sine between."""
    s = (frame - first) / (last - first)
    return 20.0 + 40.0 * math.sin(math.pi * s)


def test_the_rig_sun_moves_over_the_frames_by_the_cosine_law(tmp_path, pond, either_blender):
    masks, t0, t1 = pond(stone=False)
    passes = tmp_path / "passes"
    ground_shape = ("--object", "water:shape=ground")
    r = run(*scene_args(either_blender, masks, t0, t1, "--frames", "1-3", "--passes", passes, *ground_shape))
    assert r.exit_code == 0, r.output
    ground = (slice(HORIZON + 4, H - 2), slice(4, W - 4))
    for frame, w in zip((1, 2, 3), frames_of(passes, "W", (1, 2, 3)), strict=True):
        # a white Lambertian ground (normal up) under a sun of strength pi: W = sin(elevation)
        expected = math.sin(math.radians(sun_elevation_deg(frame, 1, 3)))
        np.testing.assert_allclose(w[ground], expected, atol=0.01)
    unlit = tmp_path / "unlit"
    r = run(*scene_args(either_blender, masks, t0, t1, "--frames", "1-2", "--light-rig", "none", "--passes", unlit))
    assert r.exit_code == 0, r.output
    assert frames_of(unlit, "W", [1])[0].max() == 0.0  # no rig, no light: W is black


def test_a_rippling_mirror_trembles_and_a_still_one_does_not(tmp_path, pond, either_blender):
    masks, t0, t1 = pond()
    water = (slice(HORIZON + 2, H), slice(0, W))
    changes = {}
    for motion in ("ripple", "none"):
        passes = tmp_path / motion
        r = run(
            *scene_args(either_blender, masks, t0, t1, "--frames", "1-2", "--passes", passes),
            *("--object", f"water:shape=ground:reflection=0.8:motion={motion}:period_frames=8"),
        )
        assert r.exit_code == 0, r.output
        first, second = frames_of(passes, "T1", (1, 2))
        changes[motion] = float(np.abs(first[water] - second[water]).mean())
    assert changes["ripple"] > 0.01, changes
    assert changes["none"] < 1e-4, changes


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ("empty", "empty"),
        ("size", "64x36"),
    ],
)
def test_bad_masks_are_exit_2_and_nothing_is_written(tmp_path, pond, bad, message):
    masks, t0, t1 = pond()
    if bad == "empty":
        write_file(masks / "stone.png", np.zeros((H, W), np.uint8))
    else:
        write_file(masks / "stone.png", np.full((H, W + 2), 255, np.uint8))
    passes = tmp_path / "passes"
    r = run(*scene_args("blender", masks, t0, t1, "--passes", passes, "-o", tmp_path / "out.mp4"))
    assert r.exit_code == 2, r.output
    assert message in r.output and "stone" in r.output, r.output
    assert not passes.exists() and not (tmp_path / "out.mp4").exists()


def test_a_bobbing_object_moves_between_frames(tmp_path, pond, either_blender):
    """motion=bob is the proxy's glTF animation; Blender's importer plays it (time 0 at frame 0):
    the lit stone's top (W above the horizon, where the sky is black) at the wave's top
    (frame 2 of a period of 8) and bottom (frame 6) is twice amplitude_px apart."""
    masks, t0, t1 = pond()
    passes = tmp_path / "passes"
    r = run(
        *scene_args(either_blender, masks, t0, t1, "--frames", "2,6", "--passes", passes),
        *("--order", "stone,water", "--object", "water:shape=ground"),
        *("--object", "stone:motion=bob:amplitude_px=4:period_frames=8"),
    )
    assert r.exit_code == 0, r.output
    rows = []
    for w in frames_of(passes, "W", (2, 6)):
        lit = w[:HORIZON, :, 0] > 0.05
        rows.append(float(np.nonzero(lit)[0].min()))
    assert 6.0 <= abs(rows[1] - rows[0]) <= 10.0, rows  # 8 px
