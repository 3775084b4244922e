"""The command line end to end: outputs checked against an independent computation of
C = T0 + W * (T1 - T0), and every error path ending in its exit code with nothing written."""

import json
import os

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from tests.imagefiles import read_file, srgb_decode, srgb_encode, write_file, write_sequence

runner = CliRunner()


def run(*args):
    result = runner.invoke(render_app, [str(a) for a in args])
    assert "Traceback" not in (result.output or ""), result.output
    return result


def reference_png(data, frame, *, display=False):
    t0, t1, w = (data[k][frame].astype(np.float64) / 255 for k in ("T0", "T1", "W"))
    if display:
        return np.clip(t0 + w * (t1 - t0), 0, 1) * 255
    t0, t1, w = srgb_decode(t0), srgb_decode(t1), srgb_decode(w)
    return np.clip(srgb_encode(t0 + w * (t1 - t0)), 0, 1) * 255


def test_png_sequence_matches_formula(seqs):
    root, data = seqs
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "out" / "c.####.png")
    assert r.exit_code == 0, r.output
    for f in range(1001, 1005):
        got = read_file(root / "out" / f"c.{f}.png").astype(float)
        assert np.abs(got - reference_png(data, f)).max() <= 1


def test_display_blend_space(seqs):
    root, data = seqs
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "d.####.png", "--blend-space", "display")
    assert r.exit_code == 0, r.output
    got = read_file(root / "d.1002.png").astype(float)
    assert np.abs(got - reference_png(data, 1002, display=True)).max() <= 1
    assert np.abs(reference_png(data, 1002, display=True) - reference_png(data, 1002)).max() > 5


def exr_inputs(root, n=3, size=(10, 14), channels_w=3, alpha=False):
    rng = np.random.default_rng(11)
    data = {}
    for label in ("T0", "T1", "W"):
        c = channels_w if label == "W" else (4 if alpha else 3)
        frames = {f: (rng.random((*size, c), dtype=np.float32) * (1 if label == "W" else 3)) for f in range(1, n + 1)}
        names = None
        if c == 1:
            names = ["Y"]
        elif c == 4:
            names = ["R", "G", "B", "A"]
        write_sequence(
            root / label,
            label.lower(),
            frames,
            ext="exr",
            channels=names,
            attrs=[("compression", "zip"), ("Artist", f"{label} artist")],
        )
        data[label] = frames
    return data


def test_exr_sequence_within_half_precision_and_metadata(tmp_path):
    data = exr_inputs(tmp_path)
    r = run(tmp_path / "T0", tmp_path / "T1", tmp_path / "W", "-o", tmp_path / "out" / "c.####.exr", "--json")
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    assert summary["frames_rendered"] == 3 and "Linear Rec.709" in summary["working_space"]
    import OpenImageIO as oiio

    for f in (1, 2, 3):
        ref = data["T0"][f] + data["W"][f] * (data["T1"][f] - data["T0"][f])
        got = read_file(tmp_path / "out" / f"c.{f:04d}.exr")
        np.testing.assert_allclose(got, ref, rtol=1e-3, atol=1e-3)
    spec = oiio.ImageInput.open(str(tmp_path / "out" / "c.0001.exr")).spec()
    assert str(spec.format) == "half" and spec.getattribute("compression") == "zip"
    assert spec.getattribute("Artist") == "T1 artist"
    assert spec.getattribute("bary-comp:version")
    assert oiio.ColorConfig().resolve(spec.getattribute("oiio:ColorSpace")) == "Linear Rec.709 (sRGB)"


def test_one_channel_w_and_alpha_rule(tmp_path):
    data = exr_inputs(tmp_path, n=1, channels_w=1, alpha=True)
    r = run(tmp_path / "T0", tmp_path / "T1", tmp_path / "W", "-o", tmp_path / "c.exr", "--exr-type", "float")
    assert r.exit_code == 0, r.output
    got = read_file(tmp_path / "c.exr")
    t0, t1, w = data["T0"][1], data["T1"][1], data["W"][1]
    assert got.shape[2] == 4
    np.testing.assert_allclose(got[..., :3], t0[..., :3] + w * (t1[..., :3] - t0[..., :3]), atol=1e-5)
    np.testing.assert_allclose(got[..., 3], t0[..., 3] + w[..., 0] * (t1[..., 3] - t0[..., 3]), atol=1e-5)


def test_still_t0_with_sequences(seqs):
    root, data = seqs
    still = write_file(root / "painting.png", data["T0"][1001])
    r = run(still, root / "T1", root / "W", "-o", root / "o" / "c.####.png")
    assert r.exit_code == 0, r.output
    got = read_file(root / "o" / "c.1004.png").astype(float)
    ref_data = dict(data, T0={1004: data["T0"][1001]})
    assert np.abs(got - reference_png(ref_data, 1004)).max() <= 1


def test_frames_option_and_pattern_inputs(seqs):
    root, _ = seqs
    r = run(
        root / "T0" / "x.####.png",
        root / "T1" / "x.%04d.png",
        root / "W" / "x.@@@@.png",
        "-o",
        root / "o" / "c.####.png",
        "--frames",
        "1002-1003",
    )
    assert r.exit_code == 0, r.output
    assert sorted(os.listdir(root / "o")) == ["c.1002.png", "c.1003.png"]


def test_frame_sets_differ_says_who_lacks_what(seqs):
    root, _ = seqs
    os.remove(root / "W" / "x.1004.png")
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "o" / "c.####.png")
    assert r.exit_code == 2
    assert "W lacks frames 1004" in r.output
    assert not (root / "o").exists()


@pytest.mark.parametrize("policy", ["error", "hold", "black"])
def test_missing_frame_policy(seqs, policy):
    root, data = seqs
    os.remove(root / "T1" / "x.1002.png")
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "o" / "c.####.png", "--missing", policy)
    if policy == "error":
        assert r.exit_code == 2 and "T1 is missing frames 1002" in r.output
        return
    assert r.exit_code == 0, r.output
    got = read_file(root / "o" / "c.1002.png").astype(float)
    t1 = data["T1"][1001] if policy == "hold" else np.zeros_like(data["T1"][1001])
    ref = reference_png(dict(data, T1={1002: t1}), 1002)
    assert np.abs(got - ref).max() <= 1


def test_resolution_mismatch_names_inputs(seqs):
    root, _ = seqs
    write_file(root / "W" / "x.1003.png", np.zeros((5, 5, 3), np.uint8))
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "o" / "c.####.png")
    assert r.exit_code == 2
    assert "16x12" in r.output and "5x5" in r.output and "x.1003.png" in r.output


def test_bad_late_frame_fails_before_any_output(tmp_path):
    frames = {f: np.zeros((4, 4, 3), np.uint8) for f in range(1, 41)}
    for label in ("T0", "T1", "W"):
        write_sequence(tmp_path / label, "x", frames)
    (tmp_path / "W" / "x.0039.png").write_bytes(b"not a png at all")
    r = run(tmp_path / "T0", tmp_path / "T1", tmp_path / "W", "-o", tmp_path / "o" / "c.####.png")
    assert r.exit_code == 2
    assert "x.0039.png" in r.output and "frame 39" in r.output
    assert not (tmp_path / "o").exists()


def test_existing_output_is_kept_without_overwrite(seqs):
    root, _ = seqs
    out = root / "c.mp4"
    out.write_bytes(b"precious")
    r = run(root / "T0", root / "T1", root / "W", "-o", out)
    assert r.exit_code == 2 and "--overwrite" in r.output
    assert out.read_bytes() == b"precious"
    r = run(root / "T0", root / "T1", root / "W", "-o", out, "--overwrite")
    assert r.exit_code == 0 and out.read_bytes() != b"precious"


def test_output_over_an_input_is_refused(seqs):
    root, _ = seqs
    before = (root / "T0" / "x.1001.png").read_bytes()
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "T0" / "x.####.png", "--overwrite")
    assert r.exit_code == 2 and "input" in r.output
    assert (root / "T0" / "x.1001.png").read_bytes() == before
    os.symlink(root / "T1" / "x.1001.png", root / "link.png")
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "link.png", "--overwrite", "--frames", "1001")
    assert r.exit_code == 2 and "overwrite an input" in r.output


def test_multi_frame_output_needs_a_token(seqs):
    root, _ = seqs
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "c.png")
    assert r.exit_code == 2 and "frame token" in r.output


@pytest.mark.parametrize(
    "args, message",
    [
        (["--frames", "x-y"], "--frames"),
        (["--missing", "maybe"], "maybe"),
        (["--t0-colorspace", "nonsense"], "unknown colour space"),
        (["--exr-compression", "lzma"], "lzma"),
        (["-w", "nosuchfilter=1"], "unknown filter"),
    ],
)
def test_usage_errors_exit_2(seqs, args, message):
    root, _ = seqs
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "o" / "c.####.png", *args)
    assert r.exit_code == 2, r.output
    assert message in r.output


def test_no_clamp_w_extrapolates(tmp_path):
    # HDR T0 and T1 that differ per channel, and weights below 0, inside and above 1 that
    # tell T0 from T1 (W = 0.5 could not).
    t0 = np.tile(np.array([0.25, 3.0, 0.5], np.float32), (2, 2, 1))
    t1 = np.tile(np.array([6.0, 0.5, 2.0], np.float32), (2, 2, 1))
    w = np.array([[[-0.5, 0.25, 1.5], [2.0, 0.75, -0.25]], [[0.1, 1.25, 0.9], [1.0, 0.0, 3.0]]], np.float32)
    for name, px in (("t0", t0), ("t1", t1), ("w", w)):
        write_file(tmp_path / f"{name}.exr", px)
    for flag, weights in (([], np.clip(w, 0, 1)), (["--no-clamp-w"], w)):
        out = tmp_path / f"o{len(flag)}.exr"
        r = run(tmp_path / "t0.exr", tmp_path / "t1.exr", tmp_path / "w.exr", "-o", out, "--exr-type", "float", *flag)
        assert r.exit_code == 0, r.output
        want = t1.astype(np.float64) * weights + t0 * (1.0 - weights)
        np.testing.assert_allclose(read_file(out), want, rtol=1e-6, atol=1e-6)


def test_list_filters_and_version():
    r = run("--list-filters")
    assert r.exit_code == 0 and "hue" in r.output and "shift_deg" in r.output
    r = run("--version")
    assert r.exit_code == 0 and "bary-comp" in r.output


def test_help_shows_examples():
    r = run("--help")
    assert r.exit_code == 0 and "Examples" in r.output and "out.mp4" in r.output


def test_help_examples_are_whole_lines_to_paste():
    # Click rewraps epilog paragraphs to the terminal; a command cut in two does not paste.
    from bary_comp.cli.app import EXAMPLES

    examples = [line.strip() for line in EXAMPLES.splitlines() if line.strip().startswith("bary-comp ")]
    shown = {line.strip() for line in CliRunner().invoke(render_app, ["--help"], terminal_width=80).output.splitlines()}
    assert len(examples) >= 9 and [e for e in examples if e not in shown] == []


def test_hostile_but_valid_names_work(tmp_path):
    rng = np.random.default_rng(9)
    root = tmp_path / "shot $(rm -rf x); ü 'q' & \"d\""
    for label in ("T0", "T1", "W"):
        write_sequence(
            root / f"{label} in*put",
            "lily pond;",
            {f: rng.integers(0, 256, (4, 4, 3)).astype(np.uint8) for f in (1, 2)},
        )
    out = root / "out dir" / "c ü.####.png"
    r = run(*(root / f"{label} in*put" for label in ("T0", "T1", "W")), "-o", out)
    assert r.exit_code == 0, r.output
    assert sorted(os.listdir(out.parent)) == ["c ü.0001.png", "c ü.0002.png"]


def test_output_inside_an_input_directory_is_refused(seqs):
    root, _ = seqs
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "W" / "comp.####.png")
    assert r.exit_code == 2 and "inside the input directory" in r.output
    assert sorted(os.listdir(root / "W")) == [f"x.{f}.png" for f in range(1001, 1005)]


@pytest.mark.parametrize("fps", ["0", "-5", "5000"])
def test_bad_fps_is_a_usage_error(seqs, fps):
    root, _ = seqs
    r = run(root / "T0", root / "T1", root / "W", "-o", root / "v.mp4", "--fps", fps)
    assert r.exit_code == 2 and "--fps" in r.output
    assert not (root / "v.mp4").exists()


@pytest.mark.parametrize("preset,want", [(None, "1"), ("3", "3")])
def test_blas_threads_default_to_one_per_frame_worker(monkeypatch, preset, want):
    from bary_comp.cli.app import main

    if preset is None:
        monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    else:
        monkeypatch.setenv("OPENBLAS_NUM_THREADS", preset)
    with pytest.raises(SystemExit):
        main(["--help"])
    assert os.environ["OPENBLAS_NUM_THREADS"] == want
