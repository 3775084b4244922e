"""The relief preview: black where no object is, and each pixel lit by its normal (a disc's
centre faces the camera, so it gets the light's forward component)."""

import math

import numpy as np

from bary_comp.objects import parse_object_options
from bary_comp.proxy import ProxyOptions, build_proxy
from bary_comp.proxy.preview import AMBIENT, LIGHT, shaded, write_preview
from tests.proxy.helpers import disc, write_masks


def test_a_disc_is_shaded_by_its_normals(tmp_path):
    folder = write_masks(tmp_path / "m", {"disc": disc(64, 64, 32, 32, 20)})
    proxy = build_proxy(folder, ProxyOptions(objects=parse_object_options(["disc:relief_px=20"])))
    image = shaded(proxy)
    assert np.all(image[~proxy.objects[0].region] == 0)
    light = LIGHT / np.linalg.norm(LIGHT)
    assert math.isclose(image[32, 32], AMBIENT + (1 - AMBIENT) * light[2], abs_tol=0.03)
    assert image[20, 22] > image[44, 42]  # the upper left faces the light
    write_preview(proxy, tmp_path / "relief.png")
    assert (tmp_path / "relief.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
