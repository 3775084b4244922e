"""The USD file: read back with usd-core, the same meshes, camera and settings."""

import math

import numpy as np
import pytest

from bary_comp.proxy.usd import prim_name, write_usd

pxr = pytest.importorskip("pxr", reason="usd-core is the usd extra")


def test_usd_round_trip(tmp_path, pond):
    from pxr import Usd, UsdGeom

    path = tmp_path / "proxy.usda"
    write_usd(pond, path)
    stage = Usd.Stage.Open(str(path))
    assert UsdGeom.GetStageUpAxis(stage) == "Y" and UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert list(stage.GetRootLayer().customLayerData["bary_resolution"]) == [96, 60]
    for obj in pond.objects:
        prim = stage.GetPrimAtPath(f"/Proxy/{prim_name(obj.name)}")
        mesh = UsdGeom.Mesh(prim)
        world = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode.Default())
        points = np.array([world.Transform(p) for p in mesh.GetPointsAttr().Get()])
        assert np.allclose(points, obj.vertices, atol=1e-5)
        assert np.array_equal(np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3), obj.faces)
        for key, value in obj.settings.properties().items():
            stored = prim.GetAttribute(f"userProperties:{key}").Get()
            assert (list(stored) if isinstance(value, list) else stored) == pytest.approx(value)
    camera = UsdGeom.Camera(stage.GetPrimAtPath("/Proxy/Camera")).GetCamera(Usd.TimeCode.Default())
    assert math.isclose(camera.GetFieldOfView(camera.FOVVertical), 40.0, rel_tol=1e-6)
    assert math.isclose(camera.aspectRatio, 96 / 60, rel_tol=1e-6)
    forward = camera.frustum.ComputeViewDirection()
    assert np.allclose(list(forward), pond.camera.basis()[2], atol=1e-6)


def test_prim_names_are_usd_identifiers():
    assert prim_name("old tree") == "old_tree" and prim_name("3rd") == "_3rd" and prim_name("é") == "_"
