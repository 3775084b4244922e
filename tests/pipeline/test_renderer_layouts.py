"""Files as renderers lay them out: Blender's multilayer EXR (rendered by Blender, committed),
multi-part files with one AOV per part (Arnold, RenderMan), Cryptomatte channels beside RGBA,
extra Z/N/P layers. Each works, or is refused with a clear message; values are checked against
numpy on the stored channels."""

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from tests.exrfiles import DATA, blend, header, stored, write_exr, write_parts
from tests.paths import PATHS, render_by

BLENDER = DATA / "blender" / "multilayer.exr"  # tests/data/blender/make_multilayer.py, Blender 3.4
COMBINED = ["ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B"]
KEY = ["ViewLayer.Combined_key.R", "ViewLayer.Combined_key.G", "ViewLayer.Combined_key.B"]


def sequence(tmp_path, label, source):
    """``source`` as a one-frame sequence folder for ``label``."""
    folder = tmp_path / label
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{label.lower()}.1001.exr").write_bytes(source.read_bytes())
    return folder / f"{label.lower()}.1001.exr"


def plain(path, shape, seed, channels=("R", "G", "B")):
    pixels = np.random.default_rng(seed).random((*shape, len(channels)), dtype=np.float32)
    return write_exr(path, pixels, channels=list(channels))


def test_blender_file_is_what_blender_wrote():
    spec = header(BLENDER)
    assert spec.getattribute("BlenderMultiChannel") and (spec.width, spec.height) == (64, 48)
    assert set(COMBINED + KEY + ["ViewLayer.Combined.A", "ViewLayer.Depth.Z", "ViewLayer.Normal.X"]) <= set(
        spec.channelnames
    )
    alpha = stored(BLENDER, ["ViewLayer.Combined.A"])
    assert alpha.min() == 0 and alpha.max() == 1  # transparent film: the alpha varies


@pytest.mark.parametrize("path", PATHS)
def test_blender_combined_is_the_default_layer(tmp_path, monkeypatch, path):
    t1 = sequence(tmp_path, "T1", BLENDER)
    t0 = plain(tmp_path / "T0" / "t0.1001.exr", (48, 64), 1, ("R", "G", "B", "A"))
    w = plain(tmp_path / "W" / "w.1001.exr", (48, 64), 2)
    render_by(path, monkeypatch, t0.parent, t1.parent, w.parent, tmp_path / "o" / "c.####.exr")
    out = tmp_path / "o" / "c.1001.exr"
    assert tuple(header(out).channelnames) == ("R", "G", "B", "A")
    assert header(out).getattribute("BlenderMultiChannel") is None  # the output is one plain layer
    weights = np.clip(stored(w), 0, 1)
    got = stored(out)
    np.testing.assert_allclose(
        got[:, :, :3], blend(stored(t0, ["R", "G", "B"]), stored(t1, COMBINED), weights), rtol=1e-6, atol=1e-7
    )
    a0, a1 = stored(t0, ["A"]), stored(t1, ["ViewLayer.Combined.A"])
    np.testing.assert_allclose(
        got[:, :, 3:], a0 + weights.mean(axis=2, keepdims=True) * (a1 - a0), rtol=1e-5, atol=1e-7
    )


@pytest.mark.parametrize("path", PATHS)
def test_blender_light_group_and_other_passes(tmp_path, monkeypatch, path):
    # T0 the whole render, T1 only the key light's group, W the normal pass (X, Y, Z).
    files = {label: sequence(tmp_path, label, BLENDER) for label in ("T0", "T1", "W")}
    render_by(
        path,
        monkeypatch,
        *(f.parent for f in files.values()),
        tmp_path / "o" / "c.####.exr",
        t1_layer="ViewLayer.Combined_key",
        w_layer="ViewLayer.Normal",
    )
    out = tmp_path / "o" / "c.1001.exr"
    normal = stored(BLENDER, ["ViewLayer.Normal.X", "ViewLayer.Normal.Y", "ViewLayer.Normal.Z"])
    ref = blend(stored(BLENDER, COMBINED), stored(BLENDER, KEY), normal)
    assert np.abs(stored(BLENDER, COMBINED) - stored(BLENDER, KEY)).max() > 0.1  # the fill light shows
    got = stored(out)
    assert tuple(header(out).channelnames)[:3] == ("R", "G", "B")
    np.testing.assert_allclose(got[:, :, :3], ref, rtol=1e-6, atol=1e-7)


def test_blender_layers_by_their_short_names(tmp_path, monkeypatch):
    # 'Combined_key' and 'Normal' name ViewLayer.Combined_key and ViewLayer.Normal: the file has one view layer.
    files = {label: sequence(tmp_path, label, BLENDER) for label in ("T0", "T1", "W")}
    out = tmp_path / "o" / "c.####.exr"
    render_by("bands", monkeypatch, *(f.parent for f in files.values()), out, t1_layer="Combined_key", w_layer="Normal")
    normal = stored(BLENDER, ["ViewLayer.Normal.X", "ViewLayer.Normal.Y", "ViewLayer.Normal.Z"])
    ref = blend(stored(BLENDER, COMBINED), stored(BLENDER, KEY), normal)
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.1001.exr")[:, :, :3], ref, rtol=1e-6, atol=1e-7)


def test_a_short_name_in_two_view_layers_is_refused(tmp_path):
    names = ["R", "G", "B"] + [f"{v}.Combined_key.{c}" for v in ("Day", "Night") for c in "RGB"]
    files = [
        write_exr(tmp_path / label / "x.1001.exr", np.zeros((8, 8, 9), np.float32), channels=names)
        for label in ("T0", "T1", "W")
    ]
    result = CliRunner().invoke(
        render_app,
        [str(f.parent) for f in files] + ["-o", str(tmp_path / "o" / "c.####.exr"), "--w-layer", "Combined_key"],
    )
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "W/x.1001.exr" in result.output
    assert "layer 'Combined_key' is ambiguous: Day.Combined_key, Night.Combined_key; name one" in result.output
    assert not (tmp_path / "o").exists()


def test_blender_depth_pass_as_one_channel(tmp_path, monkeypatch):
    files = {label: sequence(tmp_path, label, BLENDER) for label in ("T0", "T1", "W")}
    render_by(
        "bands",
        monkeypatch,
        *(f.parent for f in files.values()),
        tmp_path / "o" / "c.####.exr",
        t0_layer="ViewLayer.Depth",
        t1_layer="ViewLayer.Depth.Z",
        w_layer="ViewLayer.Combined.A",
    )
    out = tmp_path / "o" / "c.1001.exr"
    assert tuple(header(out).channelnames) == ("Z",)
    depth = stored(BLENDER, ["ViewLayer.Depth.Z"])
    np.testing.assert_allclose(stored(out), depth, rtol=1e-6)  # T0 = T1: any W gives the depth


def arnold_parts(path, seed, order=("rgba", "diffuse", "specular", "Z")):
    """One AOV per part, as Arnold and RenderMan write them: the beauty ``rgba``, ``diffuse``
    with layer-prefixed channels, ``specular`` with plain ones, and a one-channel ``Z``."""
    rng = np.random.default_rng(seed)
    layout = {
        "rgba": ["R", "G", "B", "A"],
        "diffuse": ["diffuse.R", "diffuse.G", "diffuse.B"],
        "specular": ["R", "G", "B"],
        "Z": ["Z"],
    }
    return write_parts(
        path, [(name, rng.random((24, 40, len(layout[name])), dtype=np.float32), layout[name]) for name in order]
    )


def part_values(path, name, channels):
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    index = 0
    while inp.seek_subimage(index, 0) and inp.spec().getattribute("name") != name:
        index += 1
    inp.close()
    return stored(path, channels, part=index)


@pytest.mark.parametrize("path", PATHS)
def test_multipart_one_aov_per_part(tmp_path, monkeypatch, path):
    files = {
        label: arnold_parts(tmp_path / label / f"{label.lower()}.1001.exr", seed)
        for seed, label in enumerate(("T0", "T1", "W"))
    }
    dirs = [f.parent for f in files.values()]
    render_by(path, monkeypatch, *dirs, tmp_path / "a" / "c.####.exr")
    got = stored(tmp_path / "a" / "c.1001.exr")
    rgb = ["R", "G", "B"]
    ref = blend(*(part_values(files[k], "rgba", rgb) for k in ("T0", "T1", "W")))
    np.testing.assert_allclose(got[:, :, :3], ref, rtol=1e-6, atol=1e-7)
    render_by(
        path, monkeypatch, *dirs, tmp_path / "b" / "c.####.exr", t0_layer="diffuse", t1_layer="specular", w_layer="Z"
    )
    out = tmp_path / "b" / "c.1001.exr"
    assert tuple(header(out).channelnames) == ("R", "G", "B")
    ref = blend(
        part_values(files["T0"], "diffuse", ["diffuse.R", "diffuse.G", "diffuse.B"]),
        part_values(files["T1"], "specular", rgb),
        part_values(files["W"], "Z", ["Z"]),
    )
    np.testing.assert_allclose(stored(out), ref, rtol=1e-6, atol=1e-7)


def test_multipart_beauty_part_need_not_be_first(tmp_path, monkeypatch):
    files = {
        label: arnold_parts(
            tmp_path / label / f"{label.lower()}.1001.exr", seed, order=("diffuse", "Z", "rgba", "specular")
        )
        for seed, label in enumerate(("T0", "T1", "W"))
    }
    render_by("bands", monkeypatch, *(f.parent for f in files.values()), tmp_path / "o" / "c.####.exr")
    ref = blend(*(part_values(files[k], "rgba", ["R", "G", "B"]) for k in ("T0", "T1", "W")))
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.1001.exr")[:, :, :3], ref, rtol=1e-6, atol=1e-7)


CRYPTO = [f"Crypto{kind}{rank:02d}.{c}" for kind in ("Object", "Material") for rank in (0, 1) for c in "RGBA"]


def cryptomatte_file(path, seed, tile=None):
    """RGBA in half beside two ranks of Cryptomatte object and material IDs in float, with the
    Cryptomatte metadata (name, hash, conversion, manifest)."""
    names = ["R", "G", "B", "A"] + CRYPTO
    pixels = np.random.default_rng(seed).random((30, 44, len(names)), dtype=np.float32)
    attrs = []
    for key, kind in (("a1b2c3d", "CryptoObject"), ("e4f5a6b", "CryptoMaterial")):
        attrs += [
            (f"cryptomatte/{key}/name", kind),
            (f"cryptomatte/{key}/hash", "MurmurHash3_32"),
            (f"cryptomatte/{key}/conversion", "uint32_to_float32"),
            (f"cryptomatte/{key}/manifest", '{"cube": "3f800000", "plane": "40000000"}'),
        ]
    return write_exr(
        path, pixels, channels=names, channel_types=["half"] * 4 + ["float"] * len(CRYPTO), attrs=attrs, tile=tile
    )


@pytest.mark.parametrize("path", PATHS)
def test_cryptomatte_channels_are_ignored(tmp_path, monkeypatch, path):
    files = {
        label: cryptomatte_file(
            tmp_path / label / f"{label.lower()}.1001.exr", seed, tile=(16, 16) if label == "T1" else None
        )
        for seed, label in enumerate(("T0", "T1", "W"))
    }
    render_by(path, monkeypatch, *(f.parent for f in files.values()), tmp_path / "o" / "c.####.exr")
    out = tmp_path / "o" / "c.1001.exr"
    spec = header(out)
    assert tuple(spec.channelnames) == ("R", "G", "B", "A")
    assert not [a.name for a in spec.extra_attribs if a.name.startswith("cryptomatte/")]
    rgb = ["R", "G", "B"]
    ref = blend(*(stored(files[k], rgb) for k in ("T0", "T1", "W")))
    np.testing.assert_allclose(stored(out)[:, :, :3], ref, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("path", PATHS)
def test_extra_z_n_p_layers_beside_rgba(tmp_path, monkeypatch, path):
    names = ["R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z"]
    rng = np.random.default_rng(4)
    files = {
        label: write_exr(
            tmp_path / label / f"{label.lower()}.1001.exr",
            rng.random((26, 33, len(names)), dtype=np.float32),
            channels=names,
            tile=(8, 8) if label == "W" else None,
        )
        for label in ("T0", "T1", "W")
    }
    render_by(path, monkeypatch, *(f.parent for f in files.values()), tmp_path / "o" / "c.####.exr")
    ref = blend(*(stored(files[k], ["R", "G", "B"]) for k in ("T0", "T1", "W")))
    np.testing.assert_allclose(stored(tmp_path / "o" / "c.1001.exr")[:, :, :3], ref, rtol=1e-6, atol=1e-7)


def test_a_layer_that_is_no_image_is_refused_clearly(tmp_path):
    names = ["R", "G", "B", "motion.U", "motion.V"]
    rng = np.random.default_rng(6)
    files = [
        write_exr(tmp_path / label / "x.1001.exr", rng.random((8, 8, 5), dtype=np.float32), channels=names)
        for label in ("T0", "T1", "W")
    ]
    result = CliRunner().invoke(
        render_app, [str(f.parent) for f in files] + ["-o", str(tmp_path / "o" / "c.####.exr"), "--w-layer", "motion"]
    )
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert (
        "W/x.1001.exr" in result.output
        and "unsupported channel layout in layer 'motion': motion.U, motion.V;" in result.output
    )
    assert not (tmp_path / "o").exists()
