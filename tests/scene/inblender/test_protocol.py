"""The request's checks and the camera formula of the inside package, in bary-comp's own Python
(protocol.py and camera.py import nothing of Blender at module level)."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.scene.inblender import camera, protocol
from bary_comp.scene.inblender.errors import SceneError
from tests.scene.inblender import geometry as geo

BASE = {
    "protocol": 1,
    "action": "render",
    "scene": "/s.blend",
    "paintings": {"T0": {"path": "/t0.png"}},
    "passes": [{"name": "T0", "kind": "painting", "painting": "T0"}, {"name": "W", "kind": "weight"}],
    "output": {"dir": "/out"},
}


def test_a_request_reads_with_its_defaults():
    request = protocol.parse_request(BASE)
    assert request.render == protocol.RenderSettings()
    assert request.projection == protocol.Projection("camera", None, None)
    assert request.paintings["T0"] == protocol.Painting("/t0.png", "sRGB")
    assert request.passes[1] == protocol.PassSpec("W", "weight", None, None, True)
    assert request.backdrop == "painting" and request.output_dir == "/out"


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"protocol": 2}, "protocol 2"),
        ({"action": "paint"}, "action must be one of"),
        ({"render": {"engine": "luxcore"}}, "render.engine"),
        ({"render": {"samples": 0}}, "render.samples"),
        ({"render": {"samples": True}}, "must be a number"),
        ({"frames": [1, "2"]}, "frames"),
        ({"resolution": [0, 10]}, "resolution"),
        ({"passes": [{"name": "T0", "kind": "painting", "painting": "T9"}]}, "names painting 'T9'"),
        ({"passes": [{"name": "W", "kind": "weight"}, {"name": "W", "kind": "weight"}]}, "repeat"),
        ({"passes": [{"name": "../W", "kind": "weight"}]}, "no folder name"),
        ({"objects": {"Floor": {"reflection": 1.5}}}, "reflection 1.5"),
        ({"objects": {"Floor": {"ior": 0}}}, "ior 0"),
        ({"objects": {"Floor": {"colour": [1, -1, 1]}}}, "colour"),
        ({"backdrop": "sky"}, "backdrop"),
        ({"output": {}}, "output.dir"),
    ],
)
def test_a_bad_request_names_what_is_wrong(change, words):
    with pytest.raises(SceneError) as caught:
        protocol.parse_request({**BASE, **change})
    assert words in str(caught.value)


def test_an_object_error_names_the_object():
    with pytest.raises(SceneError) as caught:
        protocol.parse_request({**BASE, "objects": {"Pond": {"transmission": -0.1}}})
    assert caught.value.object == "Pond" and str(caught.value).startswith("object 'Pond': transmission")


class _Data:
    def __init__(self, **fields):
        self.__dict__.update(
            {"type": "PERSP", "lens": 50.0, "sensor_width": 36.0, "sensor_height": 24.0, "sensor_fit": "AUTO"}
            | {"shift_x": 0.0, "shift_y": 0.0, "ortho_scale": 7.0}
            | fields
        )


class _Render:
    resolution_x, resolution_y, resolution_percentage = 96, 54, 100
    pixel_aspect_x = pixel_aspect_y = 1.0


class _Scene:
    render = _Render()


class _Camera:
    def __init__(self, data):
        self.data, self.name = data, "Camera"


@pytest.mark.parametrize("size", [(96, 54), (54, 96)])
@pytest.mark.parametrize("kind", ["PERSP", "ORTHO"])
def test_the_view_plane_matches_the_reference_camera(size, kind):
    """camera.py's (u, v) of points against tests' own camera (rays through pixel centres)."""
    shift = (0.07, -0.04)
    data = _Data(type=kind, shift_x=shift[0], shift_y=shift[1], lens=35.0, ortho_scale=5.0)
    params = camera.view_params(_Camera(data), _Scene(), size)
    reference = geo.Camera(
        (0, 0, 0), (0, 0, 0), *size, lens_mm=35.0, shift=shift, ortho_scale=5.0 if kind == "ORTHO" else None
    )
    origins, directions = reference.rays()
    points = origins + 3.0 * directions  # in the camera's space: it sits at the origin unrotated
    u, v = reference.pixel_uv()
    got = np.vectorize(lambda x, y, z: params.uv(x, y, z))(points[..., 0], points[..., 1], points[..., 2])
    assert np.allclose(got[0], u) and np.allclose(got[1], v)


def test_a_panoramic_camera_is_refused():
    with pytest.raises(SceneError, match="panoramic"):
        camera.view_params(_Camera(_Data(type="PANO")), _Scene(), (96, 54))
