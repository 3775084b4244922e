"""Output channel names: three colour channels are R, G, B (+ A); one colour channel keeps the
name T0's and T1's channels share, without their layer; a layer picked with --*-layer gives
plain names; when T0 and T1 disagree the channel is Y and the summary says why. Values are
checked against numpy on the stored channels."""

import numpy as np
import pytest

from bary_comp import render
from tests.exrfiles import blend, header, stored, write_exr
from tests.paths import PATHS, render_by

SIZE = (20, 30)  # rows, columns


def one_channel_inputs(tmp_path, names, tiled=False):
    rng = np.random.default_rng(len("".join(names)))
    files = {}
    for label, name in zip(("T0", "T1", "W"), names):
        pixels = rng.random((*SIZE, 1), dtype=np.float32)
        files[label] = write_exr(
            tmp_path / label / f"{label.lower()}.1001.exr",
            pixels,
            channels=[name],
            tile=(8, 8) if tiled and label != "T1" else None,
        )
    return files


def out_channels(path):
    return tuple(header(path).channelnames)


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("name", ["G", "Z", "mask"])
def test_one_channel_inputs_keep_their_name(tmp_path, monkeypatch, name, path):
    files = one_channel_inputs(tmp_path, [name] * 3, tiled=True)
    summary = render_by(path, monkeypatch, *(f.parent for f in files.values()), tmp_path / "o" / "c.####.exr")
    out = tmp_path / "o" / "c.1001.exr"
    assert out_channels(out) == (name,)
    np.testing.assert_allclose(stored(out), blend(*(stored(files[k]) for k in ("T0", "T1", "W"))), rtol=1e-6)
    assert not [n for n in summary.notes if "channel" in n]


def test_w_channel_name_does_not_name_the_output(tmp_path, monkeypatch):
    files = one_channel_inputs(tmp_path, ["G", "G", "Y"])
    render_by("bands", monkeypatch, *(f.parent for f in files.values()), tmp_path / "o" / "c.####.exr")
    assert out_channels(tmp_path / "o" / "c.1001.exr") == ("G",)


def test_t0_and_t1_disagreeing_give_y_and_a_note(tmp_path, monkeypatch):
    files = one_channel_inputs(tmp_path, ["G", "Z", "G"])
    summary = render_by("bands", monkeypatch, *(f.parent for f in files.values()), tmp_path / "o" / "c.####.exr")
    assert out_channels(tmp_path / "o" / "c.1001.exr") == ("Y",)
    assert "T0's channel is 'G' and T1's 'Z': the output channel is named 'Y'" in summary.notes


def test_grey_inputs_with_colour_w_give_rgb(tmp_path, monkeypatch):
    files = one_channel_inputs(tmp_path, ["G", "G", "G"])
    rgb = np.random.default_rng(3).random((*SIZE, 3), dtype=np.float32)
    write_exr(files["W"], rgb)
    render_by("bands", monkeypatch, *(f.parent for f in files.values()), tmp_path / "o" / "c.####.exr")
    out = tmp_path / "o" / "c.1001.exr"
    assert out_channels(out) == ("R", "G", "B")
    np.testing.assert_allclose(
        stored(out), blend(stored(files["T0"]), stored(files["T1"]), stored(files["W"])), rtol=1e-6
    )


def layered(path, seed):
    """A multi-layer part: RGBA beauty, a ``diffuse`` layer with alpha, a ``depth.Z`` and an
    ``N`` vector layer (``N.X``, ``N.Y``, ``N.Z``)."""
    names = ["R", "G", "B", "A", "diffuse.R", "diffuse.G", "diffuse.B", "diffuse.A", "depth.Z", "N.X", "N.Y", "N.Z"]
    pixels = np.random.default_rng(seed).random((*SIZE, len(names)), dtype=np.float32)
    return write_exr(path, pixels, channels=names, pixel_type="float")


def layered_inputs(tmp_path):
    return {
        label: layered(tmp_path / label / f"{label.lower()}.1001.exr", seed)
        for seed, label in enumerate(("T0", "T1", "W"))
    }


@pytest.mark.parametrize("path", PATHS)
def test_picked_layer_writes_plain_names(tmp_path, monkeypatch, path):
    files = layered_inputs(tmp_path)
    render_by(
        path,
        monkeypatch,
        *(f.parent for f in files.values()),
        tmp_path / "o" / "c.####.exr",
        t0_layer="diffuse",
        t1_layer="diffuse",
        w_layer="diffuse",
    )
    out = tmp_path / "o" / "c.1001.exr"
    assert out_channels(out) == ("R", "G", "B", "A")
    rgb = ["diffuse.R", "diffuse.G", "diffuse.B"]
    t0, t1, w = (stored(files[k], rgb) for k in ("T0", "T1", "W"))
    got = stored(out)
    np.testing.assert_allclose(got[:, :, :3], blend(t0, t1, w), rtol=1e-6)
    a0, a1 = (stored(files[k], ["diffuse.A"]) for k in ("T0", "T1"))
    np.testing.assert_allclose(got[:, :, 3:], a0 + w.mean(axis=2, keepdims=True) * (a1 - a0), rtol=1e-5, atol=1e-7)


def test_one_channel_picked_by_its_full_name(tmp_path, monkeypatch):
    files = layered_inputs(tmp_path)
    render_by(
        "bands",
        monkeypatch,
        *(f.parent for f in files.values()),
        tmp_path / "o" / "c.####.exr",
        t0_layer="depth.Z",
        t1_layer="depth.Z",
        w_layer="B",
    )
    out = tmp_path / "o" / "c.1001.exr"
    assert out_channels(out) == ("Z",)
    ref = blend(stored(files["T0"], ["depth.Z"]), stored(files["T1"], ["depth.Z"]), stored(files["W"], ["B"]))
    np.testing.assert_allclose(stored(out), ref, rtol=1e-6)


def test_vector_layer_is_three_channels_not_its_y(tmp_path, monkeypatch):
    files = layered_inputs(tmp_path)
    render_by("bands", monkeypatch, *(f.parent for f in files.values()), tmp_path / "o" / "c.####.exr", w_layer="N")
    xyz = stored(files["W"], ["N.X", "N.Y", "N.Z"])
    t0, t1 = (stored(files[k], ["R", "G", "B"]) for k in ("T0", "T1"))
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.1001.exr")[:, :, :3], blend(t0, t1, xyz), rtol=1e-6)


def test_unknown_name_lists_the_layers(tmp_path):
    from bary_comp.errors import InputError

    files = layered_inputs(tmp_path)
    with pytest.raises(InputError, match="no layer, part or channel named 'nope'; layers: N, depth, diffuse"):
        render(*(str(f.parent) for f in files.values()), str(tmp_path / "o.####.exr"), w_layer="nope")
