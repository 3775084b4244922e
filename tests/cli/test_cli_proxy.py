"""``bary-comp proxy``: outputs written with a summary, every bad input a named error with its
exit code and nothing written, no output overwritten or placed among the masks."""

import os

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import TOOLS
from bary_comp.proxy.gltf import glb_json
from tests.proxy.helpers import disc, rect, write_masks

runner = CliRunner()
H, W = 48, 80


def run(*args):
    result = runner.invoke(TOOLS["proxy"], ["proxy", *map(str, args)])
    assert "Traceback" not in (result.output or ""), result.output
    return result


@pytest.fixture
def masks(tmp_path):
    return write_masks(
        tmp_path / "masks",
        {"ball": disc(H, W, 30, 24, 12), "sea": rect(H, W, -1, 30, W + 1, H + 1), "sun": disc(H, W, 65, 8, 5)},
    )


def test_writes_glb_usd_preview_and_notes(tmp_path, masks):
    out = tmp_path / "out"
    out.mkdir()
    r = run(
        masks,
        "-o",
        out / "p.glb",
        "--order",
        "ball,sun,sea",
        "--object",
        "sea:shape=ground:reflection=0.7",
        "--usd",
        out / "p.usda",
        "--preview",
        out / "p.png",
        "--camera-tilt-deg",
        "20",
    )
    assert r.exit_code == 0, r.output
    assert "wrote" in r.output and "3 objects" in r.output and "tilt 20 deg" in r.output
    assert "note: 'ball' and 'sea' overlap" in r.output
    tree = glb_json((out / "p.glb").read_bytes())
    assert {n["name"] for n in tree["nodes"]} == {"ball", "sun", "sea", "Camera"}
    assert (out / "p.usda").exists() and (out / "p.png").exists()
    assert sorted(os.listdir(out)) == ["p.glb", "p.png", "p.usda"]


@pytest.mark.parametrize(
    "args, message, code",
    [
        (["--object", "sea:shape=ground", "--camera-tilt-deg=-5"], "is a ground, but its mask reaches row 30.0", 2),
        (["--object", "boat:reflection=0.5"], "no object named 'boat'; the objects are 'ball', 'sea', 'sun'", 2),
        (["--object", "sea:shape=lake"], "shape must be one of inflate, flat, ground", 2),
        (["--order", "ball,sea"], "it leaves out sun", 2),
        ([], "'ball' and 'sea' overlap", 2),
        (["--fov-deg", "190"], "--fov-deg must be in", 2),
    ],
)
def test_bad_input_is_named_and_writes_nothing(tmp_path, masks, args, message, code):
    out = tmp_path / "p.glb"
    r = run(masks, "-o", out, *args)
    assert r.exit_code == code, r.output
    assert message in r.output
    assert not out.exists()


def test_outputs_are_checked_before_any_work(tmp_path, masks):
    r = run(masks, "-o", tmp_path / "p.gltf")
    assert r.exit_code == 2 and "must end in .glb" in r.output
    r = run(masks, "-o", tmp_path / "p.glb", "--preview", os.path.join(masks, "relief.png"), "--order", "ball,sun,sea")
    assert r.exit_code == 2 and "relief.png" in r.output and not os.path.exists(os.path.join(masks, "relief.png"))
    (tmp_path / "p.glb").write_bytes(b"keep")
    r = run(masks, "-o", tmp_path / "p.glb", "--order", "ball,sun,sea")
    assert r.exit_code == 2 and (tmp_path / "p.glb").read_bytes() == b"keep"
    r = run(masks, "-o", tmp_path / "p.glb", "--order", "ball,sun,sea", "--overwrite", "-q")
    assert r.exit_code == 0 and r.output == "" and (tmp_path / "p.glb").read_bytes()[:4] == b"glTF"


def test_masks_of_different_sizes(tmp_path):
    folder = write_masks(tmp_path / "m", {"a": disc(H, W, 20, 20, 5)})
    write_masks(folder, {"b": np.ones((H, W + 2), np.float32)})
    r = run(folder, "-o", tmp_path / "p.glb")
    assert r.exit_code == 2 and "masks of different sizes" in r.output and not (tmp_path / "p.glb").exists()
