"""``bary-comp inspect``: what it finds on good inputs, and that on bad inputs it still shows what
resolves and then every problem, with exit status 2 (0 when a render would start)."""

import json

import numpy as np
from typer.testing import CliRunner

from bary_comp.cli.tools import tools_app
from tests.imagefiles import write_file, write_sequence

runner = CliRunner()


def run(*args):
    result = runner.invoke(tools_app, ["inspect", *[str(a) for a in args]])
    assert "Traceback" not in (result.output or ""), result.output
    return result


def inputs(root):
    return root / "T0", root / "T1", root / "W"


def test_good_inputs_exit_0_and_describe_everything(seqs):
    root, _ = seqs
    r = run(*inputs(root))
    assert r.exit_code == 0, r.output
    out = r.stdout
    for label in ("T0", "T1", "W"):
        assert f"sequence {root / label / 'x.####.png'}" in out
    assert "frames   1001-1004 (4 on disk)" in out
    assert "gaps     none" in out
    assert "size     16x12" in out
    assert "channels R,G,B (uint8)" in out and "display window 16x12 at (0,0)" in out
    assert "colour   sRGB Encoded Rec.709 (sRGB)" in out
    assert "blend    linear in Linear Rec.709 (sRGB)" in out
    assert "no problems" in out


def test_json_report(seqs):
    root, _ = seqs
    r = run(*inputs(root), "--json", "-w", "temporal=radius_frames=1", "--frames", "1002")
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["ok"] is True and data["problems"] == []
    t0 = data["inputs"]["T0"]
    assert t0["kind"] == "sequence" and t0["frames"] == "1001-1004" and t0["gap_count"] == 0
    assert t0["file"]["parts"][0]["channels"] == ["R", "G", "B"]
    assert t0["selection"]["colour_channels"] == 3 and t0["colour_space"]["name"].startswith("sRGB")
    render = data["render"]
    assert render["frames"] == "1002" and render["w_chain"] == "temporal=radius_frames=1"
    assert render["w_frames_read"] == "1001-1003"  # the neighbours the temporal filter needs


def test_missing_frame_is_a_gap_and_a_problem(seqs):
    root, _ = seqs
    (root / "T1" / "x.1003.png").unlink()
    r = run(*inputs(root))
    assert r.exit_code == 2
    out = r.stdout
    assert "gaps     1003 (1 missing inside the range)" in out
    assert "T1 is missing frames 1003" in out
    assert "sequence" in out.split("W:")[1]  # the other inputs are still described
    data = json.loads(run(*inputs(root), "--json").stdout)
    assert data["ok"] is False and data["inputs"]["T1"]["gaps"] == "1003"
    assert run(*inputs(root), "--missing", "hold").exit_code == 0


def test_resolution_mismatch(seqs):
    root, _ = seqs
    for f in range(1001, 1005):
        write_file(root / "W" / f"x.{f}.png", np.zeros((6, 8, 3), np.uint8))
    r = run(*inputs(root))
    assert r.exit_code == 2
    assert "size     8x6" in r.stdout.split("W:")[1]
    assert "inputs differ in resolution" in r.stdout


def test_resolution_changes_inside_one_input(seqs):
    root, _ = seqs
    write_file(root / "W" / "x.1004.png", np.zeros((6, 8, 3), np.uint8))
    r = run(*inputs(root), "--json")
    assert r.exit_code == 2
    sizes = {(s["width"], s["height"]): s["frames"] for s in json.loads(r.stdout)["inputs"]["W"]["resolutions"]}
    assert sizes == {(16, 12): "1001-1003", (8, 6): "1004"}


def test_unresolved_input_still_shows_the_others(seqs, tmp_path):
    root, _ = seqs
    r = run(tmp_path / "nowhere", root / "T1", root / "W")
    assert r.exit_code == 2
    assert "not resolved" in r.stdout.split("T1:")[0]
    assert "frames   1001-1004" in r.stdout.split("T1:")[1]
    assert "no such file, directory or sequence pattern" in r.stdout


def test_problems_the_preflight_did_not_reach_are_listed(seqs, tmp_path):
    # The pre-flight stops at the unresolved T0; inspect still reports W's unreadable frame.
    root, _ = seqs
    (root / "W" / "x.1002.png").write_bytes(b"")
    r = run(tmp_path / "nowhere", root / "T1", root / "W")
    assert r.exit_code == 2
    assert "file is empty" in r.stdout and "nowhere" in r.stdout
    assert "fix these and inspect again" in r.stdout


def test_exr_layers_fps_and_still(tmp_path):
    rng = np.random.default_rng(3)
    frames = {f: rng.random((8, 10, 6), dtype=np.float32) for f in (1, 2)}
    write_sequence(
        tmp_path / "W",
        "w",
        frames,
        ext="exr",
        channels=["diffuse.R", "diffuse.G", "diffuse.B", "spec.R", "spec.G", "spec.B"],
        attrs=[("FramesPerSecond", 25.0)],
    )
    for label in ("T0", "T1"):
        write_file(tmp_path / f"{label}.exr", rng.random((8, 10, 3), dtype=np.float32))
    r = run(tmp_path / "T0.exr", tmp_path / "T1.exr", tmp_path / "W", "--w-layer", "diffuse", "--json")
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert data["inputs"]["T0"]["kind"] == "still"
    w = data["inputs"]["W"]
    assert w["file"]["layers"] == ["diffuse", "spec"]
    assert w["selection"]["channels"] == ["diffuse.R", "diffuse.G", "diffuse.B"]
    assert w["colour_space"]["name"] == "Linear Rec.709 (sRGB)" and "openexr" in w["colour_space"]["reason"]
    assert w["file"]["fps"] == 25.0
    bad = run(tmp_path / "T0.exr", tmp_path / "T1.exr", tmp_path / "W", "--w-layer", "nope")
    assert bad.exit_code == 2 and "no layer, part or channel named 'nope'" in bad.stdout


def test_output_checked_when_given(seqs):
    root, _ = seqs
    existing = root / "out.mp4"
    existing.write_bytes(b"x")
    r = run(*inputs(root), "-o", existing)
    assert r.exit_code == 2 and "already exist" in r.stdout


def test_bad_chain_is_a_usage_error(seqs):
    root, _ = seqs
    r = run(*inputs(root), "-w", "nope")
    assert r.exit_code == 2 and "unknown filter" in r.output
