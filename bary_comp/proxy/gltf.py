"""The proxy as glTF 2.0 binary: one named mesh node per object, the camera, settings as extras.

- Object nodes are named by their objects, stand at the object's base (its lowest outline point
  at its depth; a ground's centre on the plane) and hold the mesh relative to it, so a rotation
  of the node swings the object about its base. Their extras are exactly
  ``ObjectSettings.properties()`` (``bary_shape``, ``bary_relief_px``, ``bary_reflection`` ...),
  which Blender's importer turns into custom properties and ``bary-comp scene`` reads back.
- Vertices carry normals and ``TEXCOORD_0`` (the vertex's image position over the image,
  glTF's top-left origin), so a DCC can project the painting without a projection node.
- The camera node ``Camera`` has glTF's camera (``yfov`` and ``aspectRatio``, or ``xmag`` and
  ``ymag``); glTF has no resolution, so the camera node's extras and the scene's hold
  ``bary_resolution = [width, height]`` in pixels, with the scene's ``bary_proxy`` table
  describing how the proxy was made.
- Motion (``bary_motion``, ``bary_amplitude_px``, ``bary_period_frames``) is stored in the extras
  for the scene stage; ``sway`` and ``bob`` are also written as looping glTF animations
  (``bary_comp.proxy.motion``), each object's own animation ``NAME_motion``.
"""

from __future__ import annotations

import json
import math
import os
import struct
from typing import Any

import numpy as np
import trimesh
from trimesh.exchange.gltf import export_glb
from trimesh.visual.material import PBRMaterial

from bary_comp.io.tempfiles import write_atomic
from bary_comp.proxy.model import Proxy
from bary_comp.proxy.motion import tracks
from bary_comp.version import __version__

CAMERA_NAME = "Camera"


def _depth_range(proxy: Proxy) -> tuple[float, float]:
    camera = proxy.camera
    depths = np.concatenate([camera.project(o.vertices)[2] for o in proxy.objects]) + camera.back_m
    return float(depths.min()), float(depths.max())


def camera_json(proxy: Proxy) -> dict[str, Any]:
    """glTF's camera object for the proxy's camera (clip planes around the proxy's depths)."""
    camera = proxy.camera
    nearest, farthest = _depth_range(proxy)
    znear = max(min(0.5 * nearest, 0.1), 1e-3)
    zfar = max(2.0 * farthest, 10.0 * znear)
    if camera.orthographic:
        s = camera.pixel_m
        return {
            "name": CAMERA_NAME,
            "type": "orthographic",
            "orthographic": {
                "xmag": 0.5 * camera.width_px * s,
                "ymag": 0.5 * camera.height_px * s,
                "znear": znear,
                "zfar": zfar,
            },
        }
    return {
        "name": CAMERA_NAME,
        "type": "perspective",
        "perspective": {
            "yfov": math.radians(camera.fov_deg),
            "aspectRatio": camera.aspect,
            "znear": znear,
            "zfar": zfar,
        },
    }


def camera_node(proxy: Proxy, index: int) -> dict[str, Any]:
    camera = proxy.camera
    half = -0.5 * math.radians(camera.tilt_deg)  # a pitch down about +X
    return {
        "name": CAMERA_NAME,
        "camera": index,
        "translation": [float(v) for v in camera.position],
        "rotation": [math.sin(half), 0.0, 0.0, math.cos(half)],
        "extras": {"bary_resolution": [camera.width_px, camera.height_px]},
    }


def scene_extras(proxy: Proxy) -> dict[str, Any]:
    camera = proxy.camera
    return {
        "bary_resolution": [camera.width_px, camera.height_px],
        "bary_proxy": {
            "generator": f"bary-comp {__version__}",
            "source": os.path.basename(proxy.source.rstrip(os.sep)),
            "order": list(proxy.names),
            "fov_deg": camera.fov_deg,
            "camera_tilt_deg": camera.tilt_deg,
            "orthographic": camera.orthographic,
            "camera_height_m": camera.height_m,
            "fps": proxy.fps,
        },
    }


def _scene(proxy: Proxy) -> trimesh.Scene:
    scene = trimesh.Scene()
    w, h = proxy.camera.width_px, proxy.camera.height_px
    for obj in proxy.objects:
        # trimesh takes UVs with a bottom-left origin and writes glTF's top-left one.
        uv = np.column_stack([obj.image_points[:, 0] / w, 1.0 - obj.image_points[:, 1] / h])
        material = PBRMaterial(
            name=obj.name, baseColorFactor=[204, 204, 204, 255], metallicFactor=0.0, roughnessFactor=1.0
        )
        mesh = trimesh.Trimesh(
            vertices=obj.vertices - obj.origin,
            faces=obj.faces,
            vertex_normals=obj.normals,
            visual=trimesh.visual.TextureVisuals(uv=uv, material=material),
            process=False,
        )
        transform = np.eye(4)
        transform[:3, 3] = obj.origin
        scene.add_geometry(mesh, node_name=obj.name, geom_name=obj.name, transform=transform)
    return scene


def _split(data: bytes) -> tuple[dict[str, Any], bytes]:
    tree = glb_json(data)
    length = struct.unpack_from("<I", data, 12)[0]
    rest = 20 + length
    if rest >= len(data):
        return tree, b""
    size = struct.unpack_from("<I", data, rest)[0]
    return tree, data[rest + 8 : rest + 8 + size]


def _pack(tree: dict[str, Any], binary: bytes) -> bytes:
    """A GLB file: the header, the JSON chunk padded with spaces, the BIN chunk padded with zeros."""
    content = json.dumps(tree, separators=(",", ":")).encode("utf-8")
    content += b" " * (-len(content) % 4)
    binary += b"\0" * (-len(binary) % 4)
    total = 12 + 8 + len(content) + (8 + len(binary) if binary else 0)
    out = [struct.pack("<4sII", b"glTF", 2, total), struct.pack("<I4s", len(content), b"JSON"), content]
    if binary:
        out += [struct.pack("<I4s", len(binary), b"BIN\0"), binary]
    return b"".join(out)


def _accessor(tree: dict[str, Any], chunks: list[bytes], offset: int, array: np.ndarray, kind: str) -> tuple[int, int]:
    """Append float32 ``array`` as a buffer view and accessor; (accessor index, new offset)."""
    data = np.ascontiguousarray(array, np.float32).tobytes()
    tree.setdefault("bufferViews", []).append({"buffer": 0, "byteOffset": offset, "byteLength": len(data)})
    accessor = {"bufferView": len(tree["bufferViews"]) - 1, "componentType": 5126, "count": len(array), "type": kind}
    if kind == "SCALAR":
        accessor["min"], accessor["max"] = [float(array.min())], [float(array.max())]
    tree.setdefault("accessors", []).append(accessor)
    chunks.append(data)
    return len(tree["accessors"]) - 1, offset + len(data)


def _add_animations(proxy: Proxy, tree: dict[str, Any], binary: bytes) -> bytes:
    moving = tracks(proxy)
    if not moving:
        return binary
    node_index = {node.get("name"): i for i, node in enumerate(tree["nodes"])}
    chunks = [binary]
    offset = len(binary)
    animations = tree.setdefault("animations", [])
    for track in moving:
        times, offset = _accessor(tree, chunks, offset, track.times_s, "SCALAR")
        values, offset = _accessor(tree, chunks, offset, track.values, "VEC4" if track.path == "rotation" else "VEC3")
        animations.append(
            {
                "name": f"{track.node}_motion",
                "samplers": [{"input": times, "output": values, "interpolation": "LINEAR"}],
                "channels": [{"sampler": 0, "target": {"node": node_index[track.node], "path": track.path}}],
            }
        )
    binary = b"".join(chunks)
    tree["buffers"][0]["byteLength"] = len(binary)
    return binary


def glb_bytes(proxy: Proxy) -> bytes:
    """The proxy as one GLB file's bytes."""
    tree, binary = _split(export_glb(_scene(proxy), include_normals=True))
    by_name = {node.get("name"): node for node in tree["nodes"]}
    for obj in proxy.objects:
        node = by_name[obj.name]
        node.pop("matrix", None)
        node["translation"] = [float(v) for v in obj.origin]
        node["extras"] = obj.settings.properties()
    cameras = tree.setdefault("cameras", [])
    cameras.append(camera_json(proxy))
    tree["nodes"].append(camera_node(proxy, len(cameras) - 1))
    tree["scenes"][0]["nodes"].append(len(tree["nodes"]) - 1)
    tree["scenes"][0]["extras"] = scene_extras(proxy)
    tree["asset"]["generator"] = f"bary-comp {__version__} (trimesh)"
    binary = _add_animations(proxy, tree, binary)
    return _pack(tree, binary)


def write_glb(proxy: Proxy, path: str | os.PathLike) -> None:
    """Write the proxy to ``path`` (.glb) under a temporary name, renamed when complete."""
    write_atomic(os.fspath(path), glb_bytes(proxy))


def glb_json(data: bytes) -> dict[str, Any]:
    """The JSON chunk of a GLB file's bytes."""
    magic, version, _ = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2:
        raise ValueError("not a glTF 2.0 binary file")
    length, kind = struct.unpack_from("<I4s", data, 12)
    if kind != b"JSON":
        raise ValueError("the first chunk of a GLB file is not JSON")
    return json.loads(data[20 : 20 + length])
