"""Layered PSDs: files psd-tools writes (layers, groups, masks, hidden layers, opacity, clipping)
and one GIMP 2.10 wrote (tests/data/proxy/make_gimp_psd.scm), each read against what the file
was made to hold."""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from psd_tools import PSDImage

from bary_comp.errors import InputError
from bary_comp.proxy import build_proxy
from bary_comp.proxy.psd import read_psd
from tests.proxy.helpers import disc

DATA = Path(__file__).resolve().parents[1] / "data" / "proxy"
H, W = 48, 64


def _rgba(alpha: np.ndarray) -> np.ndarray:
    out = np.zeros(alpha.shape + (4,), np.float32)
    out[..., 0] = 0.8
    out[..., 3] = alpha
    return out


def _painting(path) -> str:
    psd = PSDImage.new("RGB", (W, H))
    psd.create_pixel_layer_from_array(_rgba(np.ones((H, W), np.float32)), name="backdrop").visible = False
    psd.create_pixel_layer_from_array(_rgba(disc(H, W, 20, 20, 10)), name="ball", opacity=60)
    box = psd.create_pixel_layer_from_array(_rgba(np.ones((20, 30), np.float32)), name="box", top=25, left=30)
    # The box's mask: white over its left half, and black (its background colour) beyond its stored box.
    box.create_mask(Image.fromarray(np.full((20, 15), 255, np.uint8)), top=25, left=30)
    psd.create_pixel_layer_from_array(
        _rgba(np.ones((5, 5), np.float32)), name="shading", top=28, left=32
    ).clipping = True
    leaf = psd.create_pixel_layer_from_array(_rgba(np.ones((10, 40), np.float32)), name="leaf", top=2, left=10)
    # A group's mask is read from GIMP's file below: psd-tools 1.26 writes a group's mask that it
    # cannot read back.
    psd.create_group([leaf], name="plants")
    psd.create_group(
        [psd.create_pixel_layer_from_array(_rgba(np.ones((H, W), np.float32)), name="hidden one")], name="off"
    ).visible = False
    psd.save(str(path))
    return str(path)


def _regions(masks):
    return {n: m > 0.5 for n, m in zip(masks.names, masks.masks)}


def test_a_psd_tools_file_reads_as_its_layers(tmp_path):
    masks = read_psd(_painting(tmp_path / "p.psd"))
    assert masks.names == ("leaf", "box", "ball")  # top first; hidden, clipped and empty-group layers left out
    region = _regions(masks)
    assert np.array_equal(region["ball"], disc(H, W, 20, 20, 10) > 0.5)  # at 60 % opacity, all of it
    box = np.zeros((H, W), bool)
    box[25:45, 30:45] = True
    assert np.array_equal(region["box"], box)
    leaf = np.zeros((H, W), bool)
    leaf[2:12, 10:50] = True
    assert np.array_equal(region["leaf"], leaf)


def test_a_gimp_file_reads_as_its_layers():
    masks = read_psd(str(DATA / "gimp_layers.psd"))
    assert masks.names == ("leaf", "stem", "ball", "ground")
    region = _regions(masks)

    def box(x0, x1, y0, y1):
        out = np.zeros((H, W), bool)
        out[y0:y1, x0:x1] = True
        return out

    assert np.array_equal(region["ground"], box(0, 64, 30, 48))
    assert np.array_equal(region["stem"], box(40, 48, 8, 40))  # the group's mask hides columns 48-63
    assert np.array_equal(region["leaf"], box(24, 28, 4, 12))  # its own mask hides columns 20-23
    ys, xs = np.nonzero(region["ball"])  # a 24 px ellipse at (4, 12), at 40 % opacity
    assert (xs.min(), xs.max(), ys.min(), ys.max()) == (4, 27, 12, 35)
    assert abs(int(region["ball"].sum()) - np.pi * 144) < 20


def test_psd_errors(tmp_path):
    flat = PSDImage.new("RGB", (W, H))
    flat.save(str(tmp_path / "flat.psd"))
    with pytest.raises(InputError, match="the PSD has no layers"):
        build_proxy(str(tmp_path / "flat.psd"))
    twice = PSDImage.new("RGB", (W, H))
    for _ in range(2):
        twice.create_pixel_layer_from_array(_rgba(disc(H, W, 20, 20, 5)), name="Layer 1")
    twice.save(str(tmp_path / "twice.psd"))
    with pytest.raises(InputError, match=r"used more than once, e.g. 'Layer 1' \(2 layers\)"):
        build_proxy(str(tmp_path / "twice.psd"))
    empty = PSDImage.new("RGB", (W, H))
    empty.create_pixel_layer_from_array(_rgba(np.zeros((H, W), np.float32)), name="nothing")
    empty.save(str(tmp_path / "empty.psd"))
    with pytest.raises(InputError, match="mask 'nothing' is empty"):
        build_proxy(str(tmp_path / "empty.psd"))
    (tmp_path / "junk.psd").write_bytes(b"8BPS not really")
    with pytest.raises(InputError, match="cannot read|not a readable PSD"):
        build_proxy(str(tmp_path / "junk.psd"))
