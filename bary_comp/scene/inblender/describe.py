"""What is in a scene, and per frame a digest of what each kind of pass depends on.

``geometry`` (what T0 and T1 depend on, paintings and settings aside): every instance the
depsgraph draws, with its object's name, world matrix, render visibility, modifier settings and
evaluated mesh (vertex positions, topology, what its normals follow: deformers applied), every camera's
matrix and lens, the scene's camera and frame size. ``lighting``: every light's settings and world
matrix and the world's shader. W depends on both. The digests are SHA-256 of those values in a
fixed order; the depsgraph is the viewport's (Python has no render depsgraph), so render-only
settings enter through the objects' and modifiers' own settings.
"""

from __future__ import annotations

import hashlib
from array import array
from typing import Any

import bpy

from . import compat
from .camera import frame_size
from .passes import GEOMETRY_TYPES, geometry_objects, light_objects

ADDON_GROUP = "bary_comp"
_SKIP = {"rna_type", "name", "name_full", "session_uid", "is_evaluated", "original", "users", "tag", "is_runtime_data"}


def _value(value: Any) -> Any:
    if hasattr(value, "to_list"):
        return value.to_list()
    if hasattr(value, "__len__") and not isinstance(value, str):
        try:
            return [_value(v) for v in value]
        except TypeError:
            return repr(value)
    return value


def rna_values(struct: Any) -> list[tuple[str, Any]]:
    """The struct's own plain settings (numbers, flags, choices, strings), by name."""
    out = []
    for prop in struct.bl_rna.properties:
        if prop.identifier in _SKIP or prop.type in ("POINTER", "COLLECTION"):
            continue
        try:
            value = getattr(struct, prop.identifier)
        except AttributeError:
            continue
        out.append((prop.identifier, _value(value)))
    return out


def _matrix(matrix: Any) -> list[float]:
    return [round(c, 7) for row in matrix for c in row]


def tree_values(tree: Any) -> list[Any]:
    """A node tree's nodes (type, settings, unlinked inputs' values) and links, in a fixed order."""
    if tree is None:
        return []
    nodes = []
    for node in sorted(tree.nodes, key=lambda n: n.name):
        inputs = [
            (s.identifier, _value(s.default_value))
            for s in node.inputs
            if hasattr(s, "default_value") and not s.is_linked
        ]
        settings = [
            (k, v) for k, v in rna_values(node) if k not in ("location", "width", "height", "select", "dimensions")
        ]
        image = getattr(node, "image", None)
        nodes.append((node.bl_idname, node.name, settings, inputs, image.filepath if image is not None else None))
    links = sorted(
        (link.from_node.name, link.from_socket.identifier, link.to_node.name, link.to_socket.identifier)
        for link in tree.links
    )
    return [nodes, links]


def _mesh_digest(evaluated: Any) -> str:
    mesh = evaluated.to_mesh()
    try:
        digest = hashlib.sha256()
        positions = array("f", bytes(12 * len(mesh.vertices)))
        mesh.vertices.foreach_get("co", positions)
        corners = array("i", bytes(4 * len(mesh.loops)))
        mesh.loops.foreach_get("vertex_index", corners)
        parts: list[array[Any]] = [positions, corners, *compat.shading_parts(mesh)]
        for part in parts:
            digest.update(len(part).to_bytes(8, "little"))
            digest.update(part.tobytes())
        return digest.hexdigest()
    finally:
        evaluated.to_mesh_clear()


def _object_settings(obj: Any) -> list[Any]:
    original = obj.original
    flags = [
        (k, v)
        for k, v in rna_values(original)
        if k.startswith(("hide_render", "visible_", "is_holdout", "is_shadow_catcher"))
    ]
    modifiers = [(m.type, m.name, rna_values(m)) for m in getattr(original, "modifiers", [])]
    return [flags, modifiers]


def frame_digests(scene: Any, frame: int) -> tuple[str, str]:
    """(geometry, lighting) digests at ``frame``."""
    scene.frame_set(frame)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    geometry, lighting = hashlib.sha256(), hashlib.sha256()
    render = scene.render
    view = (frame_size(scene), render.pixel_aspect_x, render.pixel_aspect_y, scene.camera and scene.camera.name)
    blur = (render.use_motion_blur, getattr(render, "motion_blur_shutter", None))
    geometry.update(repr((view, blur)).encode())
    meshes: dict[str, str] = {}
    items: list[tuple[Any, ...]] = []
    for instance in depsgraph.object_instances:
        obj = instance.object
        matrix = _matrix(instance.matrix_world)
        if obj.type in GEOMETRY_TYPES:
            if obj.name not in meshes:
                meshes[obj.name] = _mesh_digest(obj)
            items.append(("g", obj.name, matrix, meshes[obj.name], _object_settings(obj), instance.is_instance))
        elif obj.type == "CAMERA":
            items.append(("c", obj.name, matrix, rna_values(obj.data)))
        elif obj.type == "LIGHT":
            light = obj.data
            node_tree = tree_values(light.node_tree) if getattr(light, "use_nodes", False) else []
            lit = ("l", obj.name, matrix, rna_values(light), node_tree, _object_settings(obj))
            lighting.update(repr(lit).encode())
    for item in sorted(items, key=repr):
        geometry.update(repr(item).encode())
    world = scene.world
    if world is not None:
        lighting.update(
            repr(
                (rna_values(world), tree_values(world.node_tree) if getattr(world, "use_nodes", True) else [])
            ).encode()
        )
    return geometry.hexdigest(), lighting.hexdigest()


def world_emits(scene: Any) -> bool:
    """Whether the world can light anything: a colour above black, or a shader into its output."""
    world = scene.world
    if world is None:
        return False
    if not getattr(world, "use_nodes", True) or world.node_tree is None:
        return max(world.color) > 0.0
    outputs = [n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeOutputWorld" and n.is_active_output]
    outputs = outputs or [n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeOutputWorld"]
    for output in outputs:
        surface = output.inputs["Surface"]
        if not surface.is_linked:
            continue
        node = surface.links[0].from_node
        if node.bl_idname == "ShaderNodeBackground":
            colour, strength = node.inputs["Color"], node.inputs["Strength"]
            black = not colour.is_linked and max(colour.default_value[:3]) <= 0.0
            off = not strength.is_linked and strength.default_value <= 0.0
            if black or off:
                continue
        return True
    return False


def bary_properties(obj: Any) -> dict[str, Any]:
    """The object's ``bary_*`` custom properties (its data's too, the object's winning), raw."""
    found: dict[str, Any] = {}
    for source in (obj.data, obj):
        if source is None:
            continue
        keys = source.keys()  # an ID's custom properties
        for key in keys:
            # "bary_comp" holds the add-on's property groups, whose values are these very keys
            if key.startswith("bary_") and key != ADDON_GROUP:
                found[key] = _value(source[key])
    return found


def describe(scene: Any, frames: list[int] | None) -> dict[str, Any]:
    """The describe result of docs/scene-protocol.md (less ``files``, which main adds)."""
    render = scene.render
    objects = [{"name": o.name, "type": o.type, "properties": bary_properties(o)} for o in geometry_objects(scene)]
    lights = [{"name": o.name, "type": o.data.type} for o in light_objects(scene)]
    cameras = sorted(o.name for o in scene.objects if o.type == "CAMERA")
    frames = list(range(scene.frame_start, scene.frame_end + 1)) if frames is None else frames
    geometry, lighting = {}, {}
    current = scene.frame_current
    for frame in frames:
        geometry[str(frame)], lighting[str(frame)] = frame_digests(scene, frame)
    scene.frame_set(current)
    return {
        "blender": compat.VERSION_STRING,
        "features": {
            "light_groups": compat.has_light_groups(),
            "usd": compat.has_usd(),
            "eevee": compat.engine_id("eevee"),
        },
        "working_space": compat.working_space(),
        "frame_start": scene.frame_start,
        "frame_end": scene.frame_end,
        "fps": render.fps / render.fps_base,
        "resolution": list(frame_size(scene)),
        "camera": scene.camera.name if scene.camera is not None else None,
        "cameras": cameras,
        "objects": objects,
        "lights": lights,
        "world_emits": world_emits(scene),
        "digests": {"geometry": geometry, "lighting": lighting},
    }
