"""Display and data windows: the output keeps the inputs' display window (origin and size,
negative origins included) and an EXR output's data window is that display window; every pixel
keeps its absolute coordinates, and display-window pixels outside an input's data window are 0
for that input. Checked in both render paths against numpy on the stored values, placed by their
absolute coordinates."""

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from tests.exrfiles import blend, header, stored, write_exr
from tests.imagefiles import read_file, srgb_encode
from tests.paths import PATHS, render_by

DISPLAY = (-40, -40, 80, 60)  # x, y, width, height

# Data windows (x, y, width, height) against DISPLAY, and how each input is stored.
INSIDE = (-30, -25, 50, 30)
OVERSCAN = (-50, -55, 100, 90)  # larger than the display window on every side
CORNER = (10, 0, 60, 40)  # crosses the bottom-right corner
BESIDE = (45, -40, 30, 60)  # right of the display window, touching no pixel of it
SAME = DISPLAY

CASES = {
    "inside-overscan-corner": {"T0": (SAME, None), "T1": (INSIDE, (16, 16)), "W": (OVERSCAN, (24, 20))},
    "corner-same-inside": {"T0": (CORNER, (7, 5)), "T1": (SAME, (64, 64)), "W": (INSIDE, None)},
    "t1-beside": {"T0": (OVERSCAN, None), "T1": (BESIDE, (16, 16)), "W": (SAME, None)},
    "all-beside": {"T0": (BESIDE, None), "T1": (BESIDE, (16, 16)), "W": (BESIDE, None)},
}


def make_inputs(tmp_path, case, display=DISPLAY, channels=3):
    rng = np.random.default_rng(list(CASES).index(case))
    files = {}
    for label, ((x, y, w, h), tile) in CASES[case].items():
        x, y = x + display[0] - DISPLAY[0], y + display[1] - DISPLAY[1]  # the same layout moved
        pixels = rng.random((h, w, channels), dtype=np.float32) * (1 if label == "W" else 3)
        files[label] = write_exr(
            tmp_path / label / f"{label.lower()}.1001.exr", pixels, origin=(x, y), display=display, tile=tile
        )
    return files


def reference(files):
    return blend(*(stored(files[k]) for k in ("T0", "T1", "W")))


def windows(path):
    spec = header(path)
    return (spec.x, spec.y, spec.width, spec.height), (spec.full_x, spec.full_y, spec.full_width, spec.full_height)


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("case", list(CASES))
def test_exr_output_keeps_the_display_window_and_absolute_pixels(tmp_path, monkeypatch, case, path):
    files = make_inputs(tmp_path, case)
    render_by(path, monkeypatch, *(f.parent for f in files.values()), tmp_path / "out" / "c.####.exr")
    out = tmp_path / "out" / "c.1001.exr"
    assert windows(out) == (DISPLAY, DISPLAY)
    ref = reference(files)
    np.testing.assert_allclose(stored(out), ref, rtol=1e-6, atol=1e-7)
    if case == "all-beside":
        assert not ref.any()  # no input covers the display window: zeros, not shifted pixels
    if case == "t1-beside":  # T1 counts as 0 everywhere: C = T0 * (1 - W)
        np.testing.assert_allclose(ref, stored(files["T0"]) * (1 - stored(files["W"])))


@pytest.mark.parametrize("display", [(100, 50, 80, 60), (-7, 3, 80, 60)])
def test_positive_and_odd_origins(tmp_path, monkeypatch, display):
    files = make_inputs(tmp_path, "inside-overscan-corner", display=display)
    render_by("bands", monkeypatch, *(f.parent for f in files.values()), tmp_path / "out" / "c.####.exr")
    out = tmp_path / "out" / "c.1001.exr"
    assert windows(out) == (display, display)
    np.testing.assert_allclose(stored(out), reference(files), rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("path", PATHS)
def test_png_output_holds_the_display_window(tmp_path, monkeypatch, path):
    # PNG stores no origin: the file is the display window's pixels, top-left first.
    files = make_inputs(tmp_path, "inside-overscan-corner")
    render_by(path, monkeypatch, *(f.parent for f in files.values()), tmp_path / "out" / "c.####.png")
    got = read_file(tmp_path / "out" / "c.1001.png").astype(np.float64)
    expected = np.round(np.clip(srgb_encode(reference(files)), 0, 1) * 255)
    assert got.shape == (DISPLAY[3], DISPLAY[2], 3)
    assert np.abs(got - expected).max() <= 1


def test_inputs_with_different_display_windows_are_refused(tmp_path):
    files = make_inputs(tmp_path, "corner-same-inside")
    moved = (DISPLAY[0] + 1, *DISPLAY[1:])
    write_exr(files["T1"], np.zeros((60, 80, 3), np.float32), origin=moved[:2], display=moved)
    result = CliRunner().invoke(
        render_app, [str(f.parent) for f in files.values()] + ["-o", str(tmp_path / "o.####.exr")]
    )
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "display window" in result.output and "80x60 at -40,-40" in result.output and "at -39,-40" in result.output
    assert not (tmp_path / "o.1001.exr").exists()


def test_inspect_states_the_render_origin(tmp_path):
    from bary_comp.lookdev.inspect import format_report, inspect_inputs

    files = make_inputs(tmp_path, "corner-same-inside")
    report = inspect_inputs(*(str(f.parent) for f in files.values()))
    assert report.render["origin"] == [-40, -40] and report.render["size"] == [80, 60]
    assert "size     80x60 at (-40,-40), 3 colour channel(s)" in format_report(report)
