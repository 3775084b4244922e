"""Several lights, light groups and tonal ramps on the command line, end to end: outputs against
numpy on the stored values, the spellings that must agree byte for byte, and usage errors that
exit 2 with nothing written."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.tools import tools_app
from tests.cli.test_cli import run
from tests.imagefiles import read_file, write_file

SIZE = (6, 8, 3)
FRAMES = (1, 2)


def write_frames(folder, frames):
    for f, pixels in frames.items():
        write_file(folder / f"x.{f:04d}.exr", pixels)
    return folder


def exr_inputs(root, names, *, w_high=0.5, seed=3):
    """T0 and, per light in ``names``, a painting T1_<name> and a weight W_<name>: float EXR
    sequences of two frames; weights in [0, w_high]."""
    rng = np.random.default_rng(seed)
    data = {}

    def frames(high):
        return {f: (rng.random(SIZE) * high).astype(np.float32) for f in FRAMES}

    data["T0"] = frames(3.0)
    write_frames(root / "T0", data["T0"])
    for name in names:
        data[f"T1_{name}"] = frames(3.0)
        data[f"W_{name}"] = frames(w_high)
        write_frames(root / f"T1_{name}", data[f"T1_{name}"])
        write_frames(root / f"W_{name}", data[f"W_{name}"])
    return data


def lights_reference(data, names, frame, policy="normalize"):
    t0 = data["T0"][frame].astype(np.float64)
    weights = [data[f"W_{n}"][frame].astype(np.float64) for n in names]
    if policy != "free":
        weights = [np.clip(w, 0, 1) for w in weights]
    if policy == "normalize":
        total = sum(weights)
        weights = [np.where(total > 1, w / np.where(total > 1, total, 1), w) for w in weights]
    return t0 + sum(w * (data[f"T1_{n}"][frame] - t0) for n, w in zip(names, weights))


def assert_key_and_rim(result, tmp_path, data):
    """The render exited 0 and every frame is the key and rim lights' composite."""
    assert result.exit_code == 0, result.output
    for f in FRAMES:
        got = read_file(tmp_path / "o" / f"c.{f:04d}.exr")
        np.testing.assert_allclose(got, lights_reference(data, ("key", "rim"), f), rtol=1e-5, atol=1e-5)


def test_two_lights_match_the_formula(tmp_path):
    data = exr_inputs(tmp_path, ("key", "rim"))
    out = tmp_path / "o" / "c.####.exr"
    r = run(
        tmp_path / "T0",
        "--light",
        tmp_path / "T1_key",
        tmp_path / "W_key",
        "--light",
        f"rim={tmp_path / 'T1_rim'},{tmp_path / 'W_rim'}",
        "-o",
        out,
        "--exr-type",
        "float",
    )
    assert_key_and_rim(r, tmp_path, data)


@pytest.mark.parametrize("policy", ["normalize", "clamp", "free"])
def test_weight_policy_where_weights_sum_past_one(tmp_path, policy):
    data = exr_inputs(tmp_path, ("a", "b"), w_high=1.5)
    total = sum(data[f"W_{n}"][1] for n in ("a", "b"))
    assert (total > 1).mean() > 0.3 and (data["W_a"][1] > 1).any()  # the policies differ here
    lights = []
    for n in ("a", "b"):
        lights += ["--light", f"{n}={tmp_path / f'T1_{n}'},{tmp_path / f'W_{n}'}"]
    out = tmp_path / "c.exr"
    r = run(tmp_path / "T0", *lights, "-o", out, "--frames", "1", "--exr-type", "float", "--weights", policy)
    assert r.exit_code == 0, r.output
    np.testing.assert_allclose(read_file(out), lights_reference(data, ("a", "b"), 1, policy), rtol=1e-5, atol=1e-5)


def test_a_light_s_own_filter_and_the_shared_one(tmp_path):
    data = exr_inputs(tmp_path, ("key", "rim"))
    args = [tmp_path / "T0"]
    for n in ("key", "rim"):
        args += ["--light", f"{n}={tmp_path / f'T1_{n}'},{tmp_path / f'W_{n}'}"]
    out = tmp_path / "c.exr"
    r = run(
        *args, "-o", out, "--frames", "2", "--exr-type", "float", "-w", "invert", "--light-filter", "rim=clamp=hi=0.25"
    )
    assert r.exit_code == 0, r.output
    # key has no chain of its own: -w's invert; rim's own chain replaces it.
    want = dict(data, W_key={2: 1 - data["W_key"][2]}, W_rim={2: np.minimum(data["W_rim"][2], 0.25)})
    np.testing.assert_allclose(read_file(out), lights_reference(want, ("key", "rim"), 2), rtol=1e-5, atol=1e-5)


@pytest.mark.cpu_levels
def test_spellings_of_one_light_agree_byte_for_byte(tmp_path):
    exr_inputs(tmp_path, ("key",))
    t0, t1, w = (tmp_path / k for k in ("T0", "T1_key", "W_key"))
    outputs = []
    for i, light in enumerate((["--light", f"key={t1}", w], ["--light", f"key={t1},{w}"], ["--light", t1, w])):
        out = tmp_path / f"o{i}.exr"
        assert run(t0, *light, "-o", out, "--frames", "1").exit_code == 0
        outputs.append(out)
    assert outputs[0].read_bytes() == outputs[1].read_bytes()
    # Unnamed, the light is "1": the header says so, the pixels are the same.
    np.testing.assert_array_equal(read_file(outputs[2]), read_file(outputs[0]))


def test_a_ramp_of_two_gives_today_s_composite(seqs):
    root, _ = seqs
    three = run(root / "T0", root / "T1", root / "W", "-o", root / "a" / "c.####.png")
    ramp = run("--ramp", root / "T0", root / "T1", root / "W", "-o", root / "b" / "c.####.png")
    assert three.exit_code == 0 and ramp.exit_code == 0, ramp.output
    for f in range(1001, 1005):
        # The same codes; the header names the inputs P0, P1 instead of T0, T1.
        np.testing.assert_array_equal(read_file(root / "a" / f"c.{f}.png"), read_file(root / "b" / f"c.{f}.png"))


def test_a_three_painting_ramp_matches_the_hats(tmp_path):
    rng = np.random.default_rng(5)
    paintings = [(rng.random(SIZE) * 2).astype(np.float32) for _ in range(3)]
    w = rng.random(SIZE).astype(np.float32)
    paths = [write_file(tmp_path / f"p{k}.exr", p) for k, p in enumerate(paintings)]
    write_file(tmp_path / "w.exr", w)
    out = tmp_path / "c.exr"
    r = run("--ramp", *paths, tmp_path / "w.exr", "--knots", "0,0.4,1", "-o", out, "--exr-type", "float")
    assert r.exit_code == 0, r.output
    x = w.astype(np.float64)
    b0 = np.clip((0.4 - x) / 0.4, 0, 1)
    b2 = np.clip((x - 0.4) / 0.6, 0, 1)
    b1 = 1 - b0 - b2
    want = b0 * paintings[0] + b1 * paintings[1] + b2 * paintings[2]
    np.testing.assert_allclose(read_file(out), want, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize(
    "args, message",
    [
        ("{T0} {T1}", "give T0 T1 W; or T0 with --light"),
        ("{T0} {T1} {W} {W}", "4 input(s) given"),
        ("--ramp {T0} {W}", "--ramp takes two or more paintings"),
        ("--ramp {T0} {T1} {W} --knots 0,0.4,1", "--knots: 3 knot(s) for 2 paintings"),
        ("--ramp {T0} {T1} {W} --knots 1,0", "--knots must increase"),
        ("{T0} --light {T1} {W} --light {T1} {W} --light-filter 3=blur", "no light named '3'"),
        ("{T0} --light a={T1},{W} --light a={T1},{W}", "named twice"),
        ("{T0} --light {T1} {W} --weights some", "some"),
    ],
)
def test_usage_errors_exit_2_and_write_nothing(seqs, args, message):
    root, _ = seqs
    argv = args.format(**{k: root / k for k in ("T0", "T1", "W")}).split()
    r = run(*argv, "-o", root / "o" / "c.####.png")
    assert r.exit_code == 2, r.output
    assert message in r.output
    assert not (root / "o").exists()


def test_light_groups_of_a_multilayer_w(tmp_path):
    data = exr_inputs(tmp_path, ("key", "rim"))
    names = [f"ViewLayer.Combined_{g}.{c}" for g in ("key", "rim") for c in "RGB"]
    for f in FRAMES:
        both = np.concatenate([data["W_key"][f], data["W_rim"][f]], axis=2)
        write_file(tmp_path / "render" / f"r.{f:04d}.exr", both, channels=names)
    out = tmp_path / "o" / "c.####.exr"
    r = run(
        tmp_path / "T0",
        tmp_path / "render",
        "--w-layers",
        "Combined_*",
        "--paintings",
        str(tmp_path / "T1_{light}"),
        "-o",
        out,
        "--exr-type",
        "float",
    )
    assert_key_and_rim(r, tmp_path, data)
    group = [tmp_path / "T0", tmp_path / "render", "--w-layers", "Combined_*"]
    missing = run(*group, "--paintings", "none_{light}/", "-o", tmp_path / "n" / "c.####.exr")
    assert missing.exit_code == 2 and "none_key/" in missing.output and not (tmp_path / "n").exists()


def test_inspect_takes_every_form(tmp_path):
    exr_inputs(tmp_path, ("key", "rim"))
    lights = [f"--light={n}={tmp_path / f'T1_{n}'},{tmp_path / f'W_{n}'}" for n in ("key", "rim")]
    r = CliRunner().invoke(tools_app, ["inspect", str(tmp_path / "T0"), *lights, "--json"])
    assert r.exit_code == 0, r.output
    report = json.loads(r.stdout)
    assert {"T0", "T1:key", "W:key", "T1:rim", "W:rim"} <= set(report["inputs"])
    r = CliRunner().invoke(tools_app, ["inspect", str(tmp_path / "T0"), str(tmp_path / "T1_key")])
    assert r.exit_code == 2 and "give T0 T1 W" in r.output
