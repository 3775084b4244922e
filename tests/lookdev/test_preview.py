"""``bary-comp preview``: the sheet's tiles are the render's stages (checked against an independent
computation), only the frames shown are decoded, and the sheet never replaces an input; sheets of
several lights and of a ramp (``make_preview_for``) show every painting and weight."""

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp import filters
from bary_comp.cli.tools import tools_app
from bary_comp.lookdev.preview import _GAP, _LABEL_H
from tests.imagefiles import read_file, srgb_decode, srgb_encode, write_file

runner = CliRunner()


def run(*args):
    result = runner.invoke(tools_app, ["preview", *[str(a) for a in args]])
    assert "Traceback" not in (result.output or ""), result.output
    return result


def inputs(root):
    return root / "T0", root / "T1", root / "W"


def tile(sheet, row, col, h=12, w=16):
    top = _GAP + row * (_LABEL_H + h + _GAP) + _LABEL_H
    left = _GAP + col * (w + _GAP)
    return sheet[top : top + h, left : left + w].astype(float)


def composite_reference(data, frame):
    t0, t1, w = (srgb_decode(data[k][frame] / 255.0) for k in ("T0", "T1", "W"))
    return np.clip(srgb_encode(t0 + w * (t1 - t0)), 0, 1) * 255


def test_sheet_tiles_are_the_stages(seqs):
    root, data = seqs
    out = root / "sheets" / "sheet.png"
    r = run(*inputs(root), "--frame", 1002, "--frame", 1004, "-o", out)
    assert r.exit_code == 0, r.output
    sheet = read_file(out)
    assert sheet.shape[1] == _GAP + 5 * (16 + _GAP)  # T0, T1, W, W after the chain, composite
    for row, frame in enumerate((1002, 1004)):
        assert np.abs(tile(sheet, row, 0) - data["T0"][frame]).max() <= 1
        assert np.abs(tile(sheet, row, 2) - data["W"][frame]).max() <= 1
        assert np.abs(tile(sheet, row, 3) - data["W"][frame]).max() <= 1  # no chain: W unchanged
        assert np.abs(tile(sheet, row, 4) - composite_reference(data, frame)).max() <= 1
    assert not list((root / "sheets").glob(".bctmp-*"))  # the temporary file was renamed away


def test_chain_and_compare(seqs):
    root, data = seqs
    out = root / "cmp.png"
    r = run(*inputs(root), "--frame", 1001, "-o", out, "-w", "invert", "--compare", "clamp")
    assert r.exit_code == 0, r.output
    sheet = read_file(out)
    assert sheet.shape[1] == _GAP + 7 * (16 + _GAP)
    assert np.abs(tile(sheet, 0, 3) - srgb_encode(1 - srgb_decode(data["W"][1001] / 255.0)) * 255).max() <= 1
    assert np.abs(tile(sheet, 0, 6) - composite_reference(data, 1001)).max() <= 1  # clamp: W as read


def test_decodes_only_the_frame_and_temporal_neighbours(seqs, monkeypatch):
    import bary_comp.pipeline.load as loader

    read = []
    original = loader.read_pixels

    def spy(path, *a, **k):
        read.append(path.rsplit(".", 2)[-2])
        return original(path, *a, **k)

    monkeypatch.setattr(loader, "read_pixels", spy)
    root, _ = seqs
    assert run(*inputs(root), "--frame", 1002, "-o", root / "a.png").exit_code == 0
    assert sorted(read) == ["1002"] * 3
    read.clear()
    assert run(*inputs(root), "--frame", 1002, "-o", root / "b.png", "-w", "temporal=radius_frames=1").exit_code == 0
    assert sorted(read) == ["1001", "1002", "1002", "1002", "1003"]  # T0, T1, W 1001-1003


def test_refuses_to_overwrite_an_input(seqs):
    root, _ = seqs
    target = root / "T0" / "x.1001.png"
    before = target.read_bytes()
    r = run(root / "T0" / "x.####.png", root / "T1", root / "W", "--frame", 1002, "-o", target, "--overwrite")
    assert r.exit_code == 2 and "would overwrite an input" in r.output
    assert target.read_bytes() == before
    r = run(*inputs(root), "--frame", 1002, "-o", root / "W" / "sheet.png")
    assert r.exit_code == 2 and "inside the input directory" in r.output


def test_existing_sheet_needs_overwrite(seqs):
    root, _ = seqs
    out = root / "s.png"
    out.write_bytes(b"old")
    r = run(*inputs(root), "--frame", 1001, "-o", out)
    assert r.exit_code == 2 and "--overwrite" in r.output and out.read_bytes() == b"old"
    assert run(*inputs(root), "--frame", 1001, "-o", out, "--overwrite").exit_code == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("problem", ["missing", "size"])
def test_input_problems_exit_2_and_write_nothing(seqs, problem):
    root, _ = seqs
    if problem == "missing":
        (root / "T1" / "x.1003.png").unlink()
    else:
        write_file(root / "W" / "x.1003.png", np.zeros((6, 8, 3), np.uint8))
    out = root / "p.png"
    r = run(*inputs(root), "--frame", 1003, "-o", out)
    assert r.exit_code == 2
    assert ("T1 is missing frames 1003" in r.output) if problem == "missing" else ("differ in resolution" in r.output)
    assert r.output.count("\n") <= 3 and not out.exists()


@pytest.mark.parametrize(
    "args, message",
    [
        (["-o", "sheet.jpg"], "ending in .png"),
        (["-o", "s.png", "--compare", "nope"], "--compare: unknown filter"),
        (["-o", "s.png", "--frame", "9999"], "lacks frames 9999"),
    ],
)
def test_usage_errors(seqs, args, message):
    root, _ = seqs
    full = list(args) if "--frame" in args else [*args, "--frame", "1001"]
    full = [str(root / a) if a.endswith((".png", ".jpg")) else a for a in full]
    r = run(*inputs(root), *full)
    assert r.exit_code == 2 and message in r.output, r.output


def test_tile_width_downscales(seqs):
    root, _ = seqs
    out = root / "small.png"
    assert run(*inputs(root), "--frame", 1001, "-o", out, "--tile-width", 8).exit_code == 0
    assert read_file(out).shape[1] == _GAP + 5 * (8 + _GAP)


# ---- several lights and ramps (bary_comp.lookdev.preview.make_preview_for) ---------------------


def display_codes(linear):
    """8-bit sRGB values (float) of linear light, clipped as the sheet shows it."""
    return np.clip(srgb_encode(np.clip(linear, 0, 1)), 0, 1) * 255


def test_a_sheet_of_two_lights_shows_each_painting_and_weight_and_the_composite(tmp_path):
    from bary_comp.lookdev.preview import make_preview_for
    from bary_comp.pipeline.inputs import Light, light_inputs
    from bary_comp.pipeline.options import RenderOptions
    from tests.pipeline.lights_refs import lights_reference, values, write_inputs

    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(2,))
    lights = [key, Light("rim", rim.painting, rim.weight, chain="invert")]
    out = tmp_path / "lights.png"
    summary = make_preview_for(light_inputs(base, lights, RenderOptions()), str(out), [2], RenderOptions())
    sheet = read_file(out)
    # T0, T1:key, T1:rim, W:key, W:rim, both weights as blended, the composite
    assert sheet.shape[1] == summary["width"] == _GAP + 8 * (16 + _GAP)
    t0, (t1_key, t1_rim), (w_key, w_rim) = (
        values(base, 2),
        *zip(*[(values(x.painting, 2), values(x.weight, 2)) for x in lights]),
    )
    for col, want in enumerate((t0, t1_key, t1_rim, w_key, w_rim)):
        assert np.abs(tile(sheet, 0, col) - display_codes(want)).max() <= 1, col
    # The weights as blended: rim's chain inverts it, then both are clamped and normalised.
    weights = [np.clip(w_key, 0, 1), np.clip(1 - w_rim, 0, 1)]
    total = weights[0] + weights[1]
    scale = np.where(total > 1, 1 / np.maximum(total, 1e-300), 1)
    assert np.abs(tile(sheet, 0, 5) - display_codes(weights[0] * scale)).max() <= 1
    assert np.abs(tile(sheet, 0, 6) - display_codes(weights[1] * scale)).max() <= 1
    want = lights_reference(t0, [t1_key, t1_rim], [w_key, 1 - w_rim], "normalize")
    assert np.abs(tile(sheet, 0, 7) - display_codes(want)).max() <= 1


def test_a_ramp_sheet_shows_its_paintings_and_a_compare_needs_one_weight(tmp_path):
    from bary_comp.errors import UsageError
    from bary_comp.lookdev.preview import make_preview_for
    from bary_comp.pipeline.inputs import Ramp, light_inputs, ramp_inputs
    from bary_comp.pipeline.options import RenderOptions
    from tests.pipeline.lights_refs import ramp_reference, values, write_inputs

    base, lights = write_inputs(tmp_path, ["a", "b"], frames=(1,))
    paintings = [base, lights[0].painting, lights[1].painting]
    knots = (0.0, 0.3, 1.0)
    inputs = ramp_inputs(paintings, lights[0].weight, Ramp(knots), RenderOptions())
    out = tmp_path / "ramp.png"
    make_preview_for(inputs, str(out), [1], RenderOptions(), compare=filters.parse("invert"))
    sheet = read_file(out)
    # P0, P1, P2, W, then W after chain and the composite for A (no chain) and B (invert)
    assert sheet.shape[1] == _GAP + 8 * (16 + _GAP)
    p = [values(x, 1) for x in paintings]
    w = values(lights[0].weight, 1)
    for col, want in enumerate((*p, w)):
        assert np.abs(tile(sheet, 0, col) - display_codes(want)).max() <= 1, col
    assert np.abs(tile(sheet, 0, 5) - display_codes(ramp_reference(p, w, knots))).max() <= 1
    assert np.abs(tile(sheet, 0, 7) - display_codes(ramp_reference(p, 1 - w, knots))).max() <= 1
    with pytest.raises(UsageError, match="one weight"):
        lit = light_inputs(base, lights, RenderOptions())
        make_preview_for(lit, str(tmp_path / "no.png"), [1], RenderOptions(), compare=filters.parse("invert"))
    assert not (tmp_path / "no.png").exists()


def test_the_command_line_takes_lights_and_ramps(tmp_path):
    from tests.pipeline.lights_refs import values, write_inputs

    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(3,))
    out = tmp_path / "lights.png"
    r = run(base, "--light", f"key={key.painting},{key.weight}", "--light", f"rim={rim.painting},{rim.weight}",
            "--light-filter", "rim=invert", "--frame", 3, "-o", out)  # fmt: skip
    assert r.exit_code == 0, r.output
    sheet = read_file(out)
    assert sheet.shape[1] == _GAP + 8 * (16 + _GAP)
    assert np.abs(tile(sheet, 0, 4) - display_codes(values(rim.weight, 3))).max() <= 1  # W:rim as read
    out = tmp_path / "ramp.png"
    r = run("--ramp", base, key.painting, rim.painting, key.weight, "--knots", "0,0.4,1", "--frame", 3, "-o", out)
    assert r.exit_code == 0, r.output
    assert read_file(out).shape[1] == _GAP + 6 * (16 + _GAP)  # P0, P1, P2, W, W after chain, composite
    r = run(base, "--light", f"{key.painting},{key.weight}", "--frame", 3, "-o", tmp_path / "c.png", "--compare", "x")
    assert r.exit_code == 2 and "--compare" in r.output
