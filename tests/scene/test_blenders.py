"""``bary-comp scene`` on the two real Blenders (Debian's 3.4 executable and the 5.0 bpy wheel):
tiny renders of the sample's scene (64x36, 4 samples, 3 frames), the composite against numpy on
the passes read back, the cache across runs, and a Blender killed mid-pass."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import RENDER
from bary_comp.cli.scene import scene_app
from tests.imagefiles import read_file
from tests.scene.test_signals import children_of, frames_kept, start, wait_for

SAMPLE = Path(__file__).resolve().parents[2] / "sample_sequences" / "scene"
TINY = ("--resolution", "64x36", "--samples", "4", "--frames", "1-3")

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("private_cache")]


@pytest.fixture(params=["executable", "wheel"])
def blender_args(request) -> tuple[str, str]:
    if request.param == "executable":
        return ("--blender", request.getfixturevalue("blender_executable"))
    return ("--blender-python", request.getfixturevalue("bpy_python"))


def scene_args(tmp_path, blender_args, *more):
    return (
        SAMPLE / "still-life.blend",
        "--t0-painting",
        SAMPLE / "shadow.png",
        "--t1-painting",
        SAMPLE / "lit.png",
        "--cache",
        tmp_path / "cache",
        *blender_args,
        *TINY,
        *more,
    )


def run(*args):
    result = CliRunner().invoke(scene_app(RENDER), ["scene", *map(str, args)])
    assert result.exit_code == 0, result.output
    return result


def exr_header(path):
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    spec = inp.spec()
    inp.close()
    return spec.width, spec.height, tuple(spec.channelnames), str(spec.format)


def test_passes_composite_and_cache(tmp_path, blender_args):
    passes = tmp_path / "p"
    r = run(*scene_args(tmp_path, blender_args, "--passes", passes, "-o", tmp_path / "c.####.exr", "-q", "--json"))
    first = json.loads(r.stdout)["scene"]
    for name in ("T0", "T1", "W"):
        assert sorted(os.listdir(passes / name)) == [f"{name}.000{f}.exr" for f in (1, 2, 3)]
        assert exr_header(passes / name / f"{name}.0001.exr") == (64, 36, ("R", "G", "B"), "half")
    # a still scene's paintings are rendered once; the sun moves, so W is rendered per frame
    assert first["rendered"] == {"T0": 1, "T1": 1, "W": 3}
    w1, w3 = read_file(passes / "W" / "W.0001.exr"), read_file(passes / "W" / "W.0003.exr")
    assert np.abs(w1 - w3).max() > 0.05
    for frame in (1, 2, 3):
        t0, t1, w = (read_file(passes / n / f"{n}.000{frame}.exr") for n in ("T0", "T1", "W"))
        expected = t0 + np.clip(w, 0, 1) * (t1 - t0)
        np.testing.assert_allclose(read_file(tmp_path / f"c.000{frame}.exr"), expected, atol=4e-3, rtol=2e-3)
    # a look change renders nothing; W's colour renders W alone
    look = run(*scene_args(tmp_path, blender_args, "--passes", passes, "-q", "--json", "-w", "blur=sigma_px=1"))
    assert json.loads(look.stdout)["scene"]["rendered"] == {}
    colour = run(
        *scene_args(tmp_path, blender_args, "--passes", passes, "-q", "--json", "--object", "Sphere:colour=0.5")
    )
    assert json.loads(colour.stdout)["scene"]["rendered"] == {"W": 3}
    assert not np.array_equal(read_file(passes / "W" / "W.0001.exr"), w1)


def test_separate_lights_sum_to_w(tmp_path, blender_args):
    passes = tmp_path / "p"
    run(*scene_args(tmp_path, blender_args, "--passes", passes, "-q", "--lights", "separate", "--frames", "2"))
    assert sorted(n for n in os.listdir(passes) if not n.startswith(".")) == [
        "T0",
        "T1",
        "W",
        "W_Sun",
        "W_world",
        "shot.toml",
    ]
    parts = read_file(passes / "W_Sun" / "W_Sun.0002.exr") + read_file(passes / "W_world" / "W_world.0002.exr")
    np.testing.assert_allclose(parts, read_file(passes / "W" / "W.0002.exr"), atol=5e-3, rtol=5e-3)


def test_blender_killed_mid_pass(tmp_path, blender_args):
    args = [
        *scene_args(tmp_path, blender_args, "--passes", tmp_path / "p", "-q", "--w-samples", "64", "--frames", "1-6")
    ]
    proc = start(args, tmp_path)
    wait_for(tmp_path / "p" / "W" / "W.0001.exr", timeout_s=300)
    (blender,) = children_of(proc.pid)
    os.kill(blender, signal.SIGKILL)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    assert "Blender died while rendering pass W frame" in err and "(exit -9); the frames before it are kept" in err
    kept = frames_kept(tmp_path / "p" / "W")
    assert kept and kept == [f"W.000{f}.exr" for f in range(1, len(kept) + 1)]
    assert not (tmp_path / "p" / "shot.toml").exists()


@pytest.mark.parametrize("name", ["broken.blend", "broken.glb"])
def test_a_scene_blender_cannot_open_is_bad_input(tmp_path, blender_args, name):
    broken = tmp_path / name
    broken.write_bytes(b"this is no scene at all\n" * 8)
    args = [broken, "--t0-painting", SAMPLE / "shadow.png", "--t1-painting", SAMPLE / "lit.png", *blender_args]
    result = CliRunner().invoke(scene_app(RENDER), ["scene", *map(str, args), "--cache", str(tmp_path / "c")])
    assert result.exit_code == 2, result.output
    assert str(broken) in result.output and "Traceback" not in result.output
