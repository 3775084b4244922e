"""The glTF file: read back with trimesh and as raw JSON, it holds the named meshes where the
proxy put them, the camera registered to the masks, the settings as node extras, the motion keys."""

import math

import numpy as np
import trimesh

from bary_comp.objects import settings_from_properties
from bary_comp.proxy.gltf import glb_json, write_glb


def _accessor(data: bytes, tree, index):
    accessor = tree["accessors"][index]
    view = tree["bufferViews"][accessor["bufferView"]]
    length = int.from_bytes(data[12:16], "little")
    start = 20 + length + 8 + view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[accessor["type"]]
    dtype = {5126: np.float32, 5125: np.uint32}[accessor["componentType"]]
    return np.frombuffer(data, dtype, accessor["count"] * width, start).reshape(accessor["count"], width)


def test_trimesh_reads_back_names_extras_and_camera(tmp_path, pond):
    path = tmp_path / "proxy.glb"
    write_glb(pond, path)
    scene = trimesh.load(str(path))
    assert set(scene.geometry) == {"ball", "reed", "pond"}
    assert scene.metadata["bary_resolution"] == [96, 60]
    assert scene.metadata["bary_proxy"]["order"] == ["ball", "reed", "pond"]
    for obj in pond.objects:
        transform, geometry = scene.graph[obj.name]
        world = trimesh.transform_points(scene.geometry[geometry].vertices, transform)
        assert np.allclose(world, obj.vertices, atol=1e-5)
    assert math.isclose(scene.camera.fov[1], 40.0, rel_tol=1e-6)


def test_the_json_holds_nodes_settings_camera_and_uvs(tmp_path, pond):
    path = tmp_path / "proxy.glb"
    write_glb(pond, path)
    data = path.read_bytes()
    tree = glb_json(data)
    nodes = {n["name"]: n for n in tree["nodes"]}
    for obj in pond.objects:
        assert nodes[obj.name]["extras"] == obj.settings.properties()
        # the scene stage's reading of them gives the same settings back
        assert settings_from_properties(nodes[obj.name]["extras"], obj.name) == obj.settings
    assert nodes["pond"]["extras"]["bary_reflection"] == 0.6 and nodes["pond"]["extras"]["bary_colour"] == [
        0.8,
        0.9,
        1.0,
    ]
    assert nodes["ball"]["extras"]["bary_shape"] == "inflate" and nodes["ball"]["extras"]["bary_relief_px"] > 0
    camera = nodes["Camera"]
    assert camera["extras"] == {"bary_resolution": [96, 60]}
    lens = tree["cameras"][camera["camera"]]
    assert lens["type"] == "perspective"
    assert math.isclose(lens["perspective"]["aspectRatio"], 96 / 60) and math.isclose(
        lens["perspective"]["yfov"], math.radians(40)
    )
    # The node's rotation turns glTF's -Z view axis down by the tilt.
    x, y, z, w = camera["rotation"]
    rotation = trimesh.transformations.quaternion_matrix([w, x, y, z])[:3, :3]
    assert np.allclose(rotation @ [0, 0, -1], pond.camera.basis()[2]) and np.allclose(camera["translation"], [0, 1, 0])
    # UVs are the vertices' image positions, glTF's top-left origin.
    mesh = tree["meshes"][nodes["ball"]["mesh"]]["primitives"][0]
    uv = _accessor(data, tree, mesh["attributes"]["TEXCOORD_0"])
    ball = pond.object("ball")
    assert np.allclose(uv, ball.image_points / [96, 60], atol=1e-6)
    positions = _accessor(data, tree, mesh["attributes"]["POSITION"]) + np.array(nodes["ball"]["translation"])
    px, py, _ = pond.camera.project(positions.astype(np.float64))
    assert np.abs(np.column_stack([px, py]) - ball.image_points).max() < 1e-3


def test_sway_and_bob_are_looping_animations(tmp_path, pond):
    path = tmp_path / "proxy.glb"
    write_glb(pond, path)
    data = path.read_bytes()
    tree = glb_json(data)
    nodes = [n["name"] for n in tree["nodes"]]
    animations = {a["name"]: a for a in tree["animations"]}
    assert set(animations) == {"reed_motion", "ball_motion"}
    sway = animations["reed_motion"]
    assert sway["channels"][0]["target"] == {"node": nodes.index("reed"), "path": "rotation"}
    times = _accessor(data, tree, sway["samplers"][0]["input"])[:, 0]
    keys = _accessor(data, tree, sway["samplers"][0]["output"])
    assert math.isclose(times[-1], 48 / 24, rel_tol=1e-6) and np.allclose(keys[0], keys[-1])
    reed = pond.object("reed")
    height_px = np.ptp(reed.image_points[:, 1])
    angle = 2 * np.arcsin(np.abs(keys[:, 2]).max())
    assert math.isclose(angle, 4 / height_px, rel_tol=0.01)  # the top moves amplitude_px
    bob = animations["ball_motion"]
    keys = _accessor(data, tree, bob["samplers"][0]["output"])
    ball = pond.object("ball")
    assert np.allclose(keys[:, [0, 2]], ball.origin[[0, 2]], atol=1e-6)
    metres = 3.0 * ball.depth_m / pond.camera.focal_px  # the default amplitude, 3 px at its depth
    assert math.isclose(np.ptp(keys[:, 1]) / 2, metres, rel_tol=0.01)
    assert tree["nodes"][nodes.index("ball")]["extras"]["bary_period_frames"] == 48.0
