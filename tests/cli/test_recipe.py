"""Recipes on the command line: ``bary-comp render shot.toml`` against the same command line,
``--save-recipe``, overrides, ``bary-comp inspect OUTPUT`` reading back the recipe that every
output records (read here with OpenImageIO and PyAV directly) and rendering it again."""

import json
import os
import tomllib

import numpy as np
import pytest

from bary_comp.cli.app import main
from tests.imagefiles import read_file, write_sequence
from tests.videofiles import decoded_planes


def bary(capsys, *args):
    """Run the command line in process: (exit code, stdout, stderr)."""
    with pytest.raises(SystemExit) as info:
        main([str(a) for a in args])
    out = capsys.readouterr()
    assert "Traceback" not in out.err, out.err
    return info.value.code or 0, out.out, out.err


def same_files(a, b):
    names = sorted(os.listdir(a))
    assert names and names == sorted(os.listdir(b))
    return all((a / n).read_bytes() == (b / n).read_bytes() for n in names)


def inputs(root):
    return [root / "T0", root / "T1", root / "W"]


SETTINGS = ["-w", "hue=shift_deg=40,blur=sigma_px=1.5", "--missing", "hold", "--blend-space", "display"]


@pytest.mark.cpu_levels
def test_a_recipe_renders_the_bytes_of_its_command_line(seqs, capsys):
    root, _ = seqs
    recipe = root / "shot.toml"
    code, _, err = bary(
        capsys,
        *inputs(root),
        "-o",
        root / "cli" / "c.####.exr",
        *SETTINGS,
        "--exr-type",
        "float",
        "--frames",
        "1001-1003",
        "--save-recipe",
        recipe,
        "-q",
    )
    assert code == 0, err
    data = tomllib.loads(recipe.read_text())
    assert data["inputs"] == {"T0": "T0", "T1": "T1", "W": "W", "chain": "hue=shift_deg=40.0,blur=sigma_px=1.5"}
    assert data["render"] == {"frames": "1001-1003", "missing": "hold", "blend_space": "display"}
    assert data["output"] == {"path": os.path.join("cli", "c.####.exr"), "exr_type": "float"}
    os.rename(root / "cli", root / "first")
    code, _, err = bary(capsys, "render", recipe, "-q")
    assert code == 0, err
    assert same_files(root / "first", root / "cli")


def test_options_beside_the_recipe_override_it(seqs, capsys):
    root, data = seqs
    recipe = root / "shot.toml"
    recipe.write_text(
        'version = 1\n[inputs]\nT0 = "T0"\nT1 = "T1"\nW = "W"\nchain = "invert"\n[output]\npath = "never/c.####.png"\n'
    )
    code, _, err = bary(
        capsys, "render", recipe, "-o", root / "out" / "c.####.png", "--frames", "1002", "-w", "blur=sigma_px=0", "-q"
    )
    assert code == 0, err
    assert not (root / "never").exists() and os.listdir(root / "out") == ["c.1002.png"]
    code, _, err = bary(
        capsys, *inputs(root), "-o", root / "cli" / "c.####.png", "--frames", "1002", "-w", "blur=sigma_px=0", "-q"
    )
    assert same_files(root / "out", root / "cli")


def test_save_recipe_beside_a_recipe_writes_recipe_and_overrides(seqs, capsys):
    root, _ = seqs
    (root / "s.toml").write_text(
        '[inputs]\nT0 = "T0"\nT1 = "T1"\nW = "W"\nchain = "invert"\n[render]\nmissing = "hold"\n'
    )
    code, _, err = bary(
        capsys,
        "render",
        root / "s.toml",
        "-o",
        root / "o.mp4",
        "--frames",
        "1001",
        "--save-recipe",
        root / "t.toml",
        "-q",
    )
    assert code == 0, err
    data = tomllib.loads((root / "t.toml").read_text())
    assert data["inputs"]["chain"] == "invert" and data["render"] == {"missing": "hold", "frames": "1001"}
    assert data["output"] == {"path": "o.mp4"}


def test_a_recipe_without_output_needs_one(seqs, capsys):
    root, _ = seqs
    (root / "s.toml").write_text('[inputs]\nT0 = "T0"\nT1 = "T1"\nW = "W"\n')
    code, _, err = bary(capsys, "render", root / "s.toml")
    assert code == 2 and "--output" in err


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            '[inputs]\nT0 = "T0"\nT1 = "T1"\nW = "W"\n[output]\npath = "out/c.####.png"\ncrf = "high"\n',
            "line 7: output.crf: must be an integer",
        ),
        (
            '[inputs]\nT0 = "T0"\nT1 = "T1"\nWW = "W"\n[output]\npath = "out/c.####.png"\n',
            "line 4: inputs.WW: unknown key",
        ),
        ('[inputs\nT0 = "T0"\n', "not a valid TOML recipe"),
        ('[inputs]\nT0 = "T0"\nT1 = "T1"\nW = "nothing/"\n[output]\npath = "out/c.####.png"\n', "W: no such file"),
    ],
)
def test_a_bad_recipe_writes_nothing(seqs, capsys, text, message):
    root, _ = seqs
    (root / "bad.toml").write_text(text)
    code, _, err = bary(capsys, "render", root / "bad.toml", "--save-recipe", root / "again.toml")
    assert code == 2 and message in err, err
    assert "bad.toml" in err or str(root / "nothing") in err
    assert not (root / "out").exists() and not (root / "again.toml").exists()


def test_render_help_documents_recipes(capsys):
    code, out, _ = bary(capsys, "render", "--help")
    assert code == 0
    for part in ("[inputs]", "[[inputs.light]]", "paintings", "--save-recipe", "overrides", "inspect OUTPUT"):
        assert part in out


def recorded(path):
    """The recipe text as the file holds it, read without bary-comp."""
    if str(path).endswith((".mp4", ".mov", ".mkv")):
        import av

        with av.open(str(path)) as container:
            return {k.lower(): v for k, v in container.metadata.items()}["bary-comp:recipe"]
    import OpenImageIO as oiio

    image = oiio.ImageInput.open(str(path))
    spec = image.spec()
    image.close()
    if str(path).endswith(".dpx"):
        return bytes(spec.getattribute("dpx:UserData")).decode()
    return spec.getattribute("ImageDescription" if str(path).endswith((".tif", ".jpg")) else "bary-comp:recipe")


def pixels(path) -> list[np.ndarray]:
    """An image's pixels, or every plane of every frame of a video."""
    if str(path).endswith((".mp4", ".mov", ".mkv")):
        return [plane for planes, *_ in decoded_planes(path) for plane in planes]
    return [read_file(path)]


@pytest.mark.parametrize(
    ("output", "first"),
    [
        ("c.####.exr", "c.1001.exr"),
        ("c.####.png", "c.1001.png"),
        ("c.####.tif", "c.1001.tif"),
        ("c.####.jpg", "c.1001.jpg"),
        ("c.####.dpx", "c.1001.dpx"),
        ("c.mp4", "c.mp4"),
        ("c.mov", "c.mov"),
        ("c.mkv", "c.mkv"),
    ],
)
def test_every_output_records_a_recipe_that_renders_it_again(seqs, capsys, monkeypatch, output, first):
    root, _ = seqs
    out = root / "a" / output
    monkeypatch.chdir(root)  # relative inputs on the command line: the recorded recipe has them absolute
    code, _, err = bary(capsys, "T0", "T1", "W", "-o", out, *SETTINGS, "-q")
    assert code == 0, err
    text = recorded(root / "a" / first)
    data = tomllib.loads(text)
    assert data["inputs"] == {
        "T0": str(root / "T0"),
        "T1": str(root / "T1"),
        "W": str(root / "W"),
        "chain": "hue=shift_deg=40.0,blur=sigma_px=1.5",
    }
    assert data["render"] == {"missing": "hold", "blend_space": "display"}
    assert "output" not in data  # the file is where it is: inspect puts its path back

    code, shown, err = bary(capsys, "inspect", out, "--save-recipe", root / "again.toml")
    assert code == 0, err
    assert tomllib.loads(shown)["output"] == {"path": str(out)}
    if not output.endswith((".mp4", ".mov", ".mkv")):
        assert tomllib.loads(shown)["render"]["frames"] == "1001-1004"  # the frames on disk
    code, _, err = bary(capsys, "render", root / "again.toml", "-o", root / "b" / output, "-q")
    assert code == 0, err
    for name in os.listdir(root / "a"):
        again, first_time = pixels(root / "b" / name), pixels(root / "a" / name)
        assert len(again) == len(first_time)
        for a, b in zip(again, first_time, strict=True):
            np.testing.assert_array_equal(a, b)


def test_a_single_image_records_its_frame(seqs, capsys):
    root, _ = seqs
    code, _, err = bary(capsys, *inputs(root), "-o", root / "one.png", "--frames", "1003", *SETTINGS, "-q")
    assert code == 0, err
    assert tomllib.loads(recorded(root / "one.png"))["render"]["frames"] == "1003"
    code, _, err = bary(capsys, "inspect", root / "one.png", "--save-recipe", root / "again.toml")
    code, _, err = bary(capsys, "render", root / "again.toml", "-o", root / "two.png", "-q")
    assert code == 0, err
    np.testing.assert_array_equal(read_file(root / "two.png"), read_file(root / "one.png"))


def test_inspect_json_and_three_inputs_still_inspect(seqs, capsys):
    root, _ = seqs
    code, _, err = bary(capsys, *inputs(root), "-o", root / "a" / "c.####.png", "-q")
    code, out, _ = bary(capsys, "inspect", root / "a" / "c.1002.png", "--json")
    assert code == 0
    report = json.loads(out)
    assert report["output"] == str(root / "a" / "c.1002.png")
    assert report["recipe"]["inputs"]["T0"] == str(root / "T0")
    assert tomllib.loads(report["toml"]) == report["recipe"]
    code, out, _ = bary(capsys, "inspect", *inputs(root))
    assert code == 0 and "no problems: a render would start" in out


def test_inspect_a_recipe_runs_its_pre_flight(seqs, capsys):
    root, _ = seqs
    (root / "s.toml").write_text('[inputs]\nT0 = "T0"\nT1 = "T1"\nW = "none"\n[output]\npath = "o.mp4"\n')
    code, out, _ = bary(capsys, "inspect", root / "s.toml")
    assert code == 2 and f"{root / 'none'}: W: no such file" in out
    (root / "s.toml").write_text('[inputs]\nT0 = "T0"\nT1 = "T1"\nW = "W"\n[output]\npath = "o.mp4"\n')
    code, out, _ = bary(capsys, "inspect", root / "s.toml", "--json", "--save-recipe", root / "t.toml")
    assert code == 0 and json.loads(out)["render"]["output"]["spec"] == str(root / "o.mp4")
    assert tomllib.loads((root / "t.toml").read_text())["inputs"] == {"T0": "T0", "T1": "T1", "W": "W"}
    (root / "s.toml").write_text('[inputs]\nT0 = "T0"\n')
    code, _, err = bary(capsys, "inspect", root / "s.toml")
    assert code == 2 and "line 1: inputs.T1: missing" in err


def test_inspect_an_output_without_a_recipe(seqs, capsys):
    root, _ = seqs
    code, _, err = bary(capsys, "inspect", root / "T0" / "x.1001.png")
    assert code == 2 and "holds no bary-comp recipe" in err and "x.1001.png" in err
    code, _, err = bary(capsys, *inputs(root), "-o", root / "h" / "c.####.hdr", "-q")
    assert code == 0, err
    code, _, err = bary(capsys, "inspect", root / "h" / "c.####.hdr")
    assert code == 2 and "holds no bary-comp recipe" in err
    code, _, err = bary(capsys, "inspect", root / "none" / "c.####.exr")
    assert code == 2 and "not an output bary-comp can read" in err


def test_a_composite_of_a_composite_records_its_own_recipe_once(seqs, capsys):
    root, _ = seqs
    code, _, err = bary(capsys, *inputs(root), "-o", root / "p" / "c.####.png", "-q")
    assert code == 0, err
    code, _, err = bary(capsys, root / "T0", root / "p", root / "W", "-o", root / "q" / "c.####.png", "-q")
    assert code == 0, err
    data = (root / "q" / "c.1001.png").read_bytes()
    assert data.count(b"iTXtbary-comp:recipe\0") == 1 and data.count(b"iTXtbary-comp:T1\0") == 1
    assert tomllib.loads(recorded(root / "q" / "c.1001.png"))["inputs"]["T1"] == str(root / "p")


@pytest.mark.cpu_levels
def test_farm_chunks_and_other_folders_record_the_same_recipe(seqs, capsys):
    root, _ = seqs
    # Settings of one run (frames, jobs, overwrite, resume) differ; the recorded recipe may not.
    runs = (
        ("one", ["--frames", "1001-1004", "-j", "2", "--overwrite"]),
        ("chunks", ["--frames", "1001-1002", "-j", "1"]),
        ("chunks", ["--frames", "1003-1004", "--resume"]),
    )
    for folder, settings in runs:
        code, _, err = bary(capsys, *inputs(root), "-o", root / folder / "c.####.exr", *settings, "-q")
        assert code == 0, err
    assert same_files(root / "one", root / "chunks")


def more_sequences(root, *labels):
    rng = np.random.default_rng(9)
    for label in labels:
        frames = {f: rng.integers(0, 256, (12, 16, 3)).astype(np.uint8) for f in range(1001, 1004)}
        write_sequence(root / label, "x", frames)


def test_a_recipe_of_several_lights_renders_the_bytes_of_its_command_line(tmp_path, capsys):
    more_sequences(tmp_path, "T0", "T1 key", "W_key", "T1_rim", "W_rim")  # a space in a path, too
    (tmp_path / "lights.toml").write_text(
        '[inputs]\nT0 = "T0"\n'
        '[[inputs.light]]\nname = "key"\npainting = "T1 key"\nweight = "W_key"\nchain = "hue=shift_deg=25"\n'
        'weight_colorspace = "sRGB"\n'
        '[[inputs.light]]\nname = "rim"\npainting = "T1_rim"\nweight = "W_rim"\n'
        '[render]\nweights = "free"\n[output]\npath = "a/c.####.exr"\n'
    )
    code, _, err = bary(capsys, "render", tmp_path / "lights.toml", "-q")
    assert code == 0, err
    code, _, err = bary(
        capsys,
        tmp_path / "T0",
        "--light",
        f"key={tmp_path / 'T1 key'}",
        tmp_path / "W_key",
        "--light",
        f"rim={tmp_path / 'T1_rim'},{tmp_path / 'W_rim'}",
        "--light-filter",
        "key=hue=shift_deg=25",
        "--light-colorspace",
        "key:weight=sRGB",
        "--weights",
        "free",
        "-o",
        tmp_path / "cli" / "c.####.exr",
        "--save-recipe",
        tmp_path / "saved.toml",
        "-q",
    )
    assert code == 0, err
    assert same_files(tmp_path / "a", tmp_path / "cli")
    # The recipe of that command line renders the same bytes.
    code, _, err = bary(capsys, "render", tmp_path / "saved.toml", "-o", tmp_path / "saved" / "c.####.exr", "-q")
    assert code == 0, err
    assert same_files(tmp_path / "saved", tmp_path / "cli")
    # Rendered again from what it recorded, through the command line.
    code, _, err = bary(capsys, "inspect", tmp_path / "a" / "c.####.exr", "--save-recipe", tmp_path / "again.toml")
    code, _, err = bary(capsys, "render", tmp_path / "again.toml", "-o", tmp_path / "b" / "c.####.exr", "-q")
    assert code == 0, err
    for name in os.listdir(tmp_path / "a"):
        np.testing.assert_array_equal(read_file(tmp_path / "b" / name), read_file(tmp_path / "a" / name))


def test_a_ramp_recipe_renders_the_bytes_of_its_command_line(tmp_path, capsys):
    more_sequences(tmp_path, "shadow", "mid", "lit", "W")
    (tmp_path / "ramp.toml").write_text(
        '[inputs]\npaintings = ["shadow", "mid", "lit"]\nW = "W"\nknots = [0, 0.35, 1]\nbasis = "bernstein"\n'
        'chain = "blur=sigma_px=1"\n[output]\npath = "a/c.####.png"\n'
    )
    code, _, err = bary(capsys, "render", tmp_path / "ramp.toml", "-q")
    assert code == 0, err
    paths = [tmp_path / p for p in ("shadow", "mid", "lit", "W")]
    code, _, err = bary(
        capsys, "--ramp", *paths, "--knots", "0,0.35,1", "--basis", "bernstein", "-w", "blur=sigma_px=1",
        "-o", tmp_path / "cli" / "c.####.png", "-q",
    )  # fmt: skip
    assert code == 0, err
    assert same_files(tmp_path / "a", tmp_path / "cli")


def test_a_light_name_the_command_line_cannot_take(tmp_path, capsys):
    more_sequences(tmp_path, "T0", "T1", "W")
    (tmp_path / "s.toml").write_text(
        '[inputs]\nT0 = "T0"\n[[inputs.light]]\nname = "key light"\npainting = "T1"\nweight = "W"\n'
        '[output]\npath = "a/c.####.png"\n'
    )
    code, _, err = bary(capsys, "render", tmp_path / "s.toml")
    assert code == 2 and f"{tmp_path / 's.toml'}: the light 'key light'" in err and not (tmp_path / "a").exists()
