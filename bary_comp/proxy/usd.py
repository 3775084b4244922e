"""The proxy as USD (``usd-core``, the ``usd`` extra): the same meshes, camera and settings.

The stage is Y up in metres. Each object is a ``Mesh`` under ``/Proxy`` (named by the object,
with characters USD does not take in names replaced by ``_``; the object's own name is the prim's
``displayName``), translated to its base like the glTF node, with normals and the ``st`` primvar
(its image position over the image, bottom-left origin as USD's ``st`` has it). The settings are
``userProperties:bary_*`` attributes (which Blender's USD importer makes custom properties), and
the camera ``/Proxy/Camera`` carries ``userProperties:bary_resolution``, as does the stage's
``customLayerData``.
"""

from __future__ import annotations

import math
import os
import re
import shutil

import numpy as np

from bary_comp.errors import RenderError
from bary_comp.io.tempfiles import done, temp_path_for
from bary_comp.proxy.model import Proxy

#: The film back height of the USD camera, in tenths of a scene unit (USD's lens unit; the ratio
#: of the focal length to it is what sets the field of view).
APERTURE = 24.0


def prim_name(name: str) -> str:
    """A USD prim name for an object's name (letters, digits, ``_``; not starting with a digit)."""
    out = re.sub(r"[^A-Za-z0-9_]", "_", name)
    return "_" + out if not out or out[0].isdigit() else out


def _value(value):
    return [float(v) for v in value] if isinstance(value, list) else value


def _write_stage(proxy: Proxy, path: str) -> None:
    from pxr import Gf, Sdf, Usd, UsdGeom, Vt  # usd-core: about 0.5 s of imports, on this path only

    stage = Usd.Stage.CreateNew(path)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    root = UsdGeom.Xform.Define(stage, "/Proxy")
    stage.SetDefaultPrim(root.GetPrim())
    camera = proxy.camera
    stage.SetMetadata("customLayerData", {"bary_resolution": Vt.IntArray([camera.width_px, camera.height_px])})
    used: set[str] = {"Camera"}
    w, h = camera.width_px, camera.height_px
    for obj in proxy.objects:
        name = prim_name(obj.name)
        while name in used:
            name += "_"
        used.add(name)
        mesh = UsdGeom.Mesh.Define(stage, f"/Proxy/{name}")
        prim = mesh.GetPrim()
        prim.SetDisplayName(obj.name)
        mesh.AddTranslateOp().Set(Gf.Vec3d(*map(float, obj.origin)))
        mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy((obj.vertices - obj.origin).astype(np.float32)))
        mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(obj.faces), 3, np.int32)))
        # USD's default orientation is right-handed, as glTF's counter-clockwise front faces.
        mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(obj.faces.astype(np.int32).ravel()))
        mesh.CreateNormalsAttr(Vt.Vec3fArray.FromNumpy(obj.normals.astype(np.float32)))
        mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
        mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        st = np.column_stack([obj.image_points[:, 0] / w, 1.0 - obj.image_points[:, 1] / h]).astype(np.float32)
        primvar = UsdGeom.PrimvarsAPI(prim).CreatePrimvar(
            "st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.vertex
        )
        primvar.Set(Vt.Vec2fArray.FromNumpy(st))
        for key, value in obj.settings.properties().items():
            value = _value(value)
            kind = (
                Sdf.ValueTypeNames.Bool
                if isinstance(value, bool)
                else Sdf.ValueTypeNames.String
                if isinstance(value, str)
                else Sdf.ValueTypeNames.Double3
                if isinstance(value, list)
                else Sdf.ValueTypeNames.Double
            )
            prim.CreateAttribute(f"userProperties:{key}", kind, custom=True).Set(
                Gf.Vec3d(*value) if isinstance(value, list) else value
            )
    cam = UsdGeom.Camera.Define(stage, "/Proxy/Camera")
    cam.AddTranslateOp().Set(Gf.Vec3d(*map(float, camera.position)))
    cam.AddRotateXOp().Set(-camera.tilt_deg)
    if camera.orthographic:
        cam.CreateProjectionAttr(UsdGeom.Tokens.orthographic)
        cam.CreateHorizontalApertureAttr(10.0 * w * camera.pixel_m)
        cam.CreateVerticalApertureAttr(10.0 * h * camera.pixel_m)
    else:
        cam.CreateProjectionAttr(UsdGeom.Tokens.perspective)
        cam.CreateVerticalApertureAttr(APERTURE)
        cam.CreateHorizontalApertureAttr(APERTURE * camera.aspect)
        cam.CreateFocalLengthAttr(0.5 * APERTURE / math.tan(math.radians(camera.fov_deg) / 2))
    cam.GetPrim().CreateAttribute("userProperties:bary_resolution", Sdf.ValueTypeNames.Int2, custom=True).Set(
        Gf.Vec2i(w, h)
    )
    stage.GetRootLayer().Save()


def write_usd(proxy: Proxy, path: str | os.PathLike) -> None:
    """Write the proxy as USD (.usd, .usda, .usdc) under a temporary name, renamed when complete."""
    path = os.fspath(path)
    tmp = temp_path_for(path)
    try:
        _write_stage(proxy, tmp)
        shutil.move(tmp, path)
    except OSError as exc:
        raise RenderError(f"writing failed ({exc.strerror or exc})", path=path) from None
    finally:
        done(tmp)
