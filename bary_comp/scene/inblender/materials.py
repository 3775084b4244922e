"""The shader graphs: a painting projected per shading point, and the T and W surfaces.

Projection (docs/scene-protocol.md, "Projection"): the shading point's position in the projection
camera's space, then the perspective divide, then Blender's view plane (camera.py) gives the
painting's (u, v), all in the node graph, per shading point and per sample; no UVs, so a one-quad
floor does not swim. ``camera`` projection reads the position from a Texture Coordinate node's
Object output for the render camera, whose constants (lens, sensor, shift, aspect) are set again at
every frame. ``sticky`` projection reads it from the mesh attribute ``bary_rest_proj``: each
vertex's position in the projection camera's space at the projection frame (passes.py writes it),
interpolated over the faces as the mesh moves and deforms, so the texture goes with the object.

Surfaces, per object (k_s reflection, t transmission, eta ior):
``(1 - t) * ((1 - k_s) * base + k_s * mirror) + t * refraction(eta)``, with ``base`` the projected
painting as an Emission of strength 1 (T passes) or a Diffuse BSDF of the object's colour (W); the
mirror a Glossy BSDF and the refraction a Refraction BSDF, both white and sharp. With ``fresnel``
the mirror's weight is the Fresnel term of eta instead of the constant k_s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import bpy

from . import compat
from .camera import ViewParams
from .errors import SceneError
from .protocol import Look, Painting

REST_ATTRIBUTE = "bary_rest_proj"
ASPECT_TOLERANCE = 0.01  # a painting's width/height may differ from the frame's by 1%


def load_painting(key: str, painting: Painting, frame_aspect: float) -> Any:
    """The painting as a Blender image, decoded to linear by its colour space, checked readable
    and of the frame's aspect."""
    try:
        image = bpy.data.images.load(painting.path, check_existing=True)
    except RuntimeError:
        raise SceneError(f"painting {key}: no such file or not readable", path=painting.path) from None
    width, height = image.size[:]  # loads the pixels: Blender reads images lazily
    if width == 0 or height == 0 or not image.has_data:
        raise SceneError(f"painting {key}: Blender cannot read it as an image", path=painting.path)
    image.colorspace_settings.name = compat.colourspace(painting.colourspace, path=painting.path)
    image_aspect = width / height
    if abs(image_aspect / frame_aspect - 1.0) > ASPECT_TOLERANCE:
        raise SceneError(
            f"painting {key} is {width}x{height} (aspect {image_aspect:.4f}), the camera's frame has aspect "
            f"{frame_aspect:.4f}; they must agree within {ASPECT_TOLERANCE:.0%}",
            path=painting.path,
        )
    return image


@dataclass
class ProjectionNodes:
    """The nodes of one material's projection whose values follow the camera."""

    coordinates: Any  # the Texture Coordinate node (camera mode), or None (sticky)
    depth: Any  # Math MULTIPLY_ADD: -z (perspective) or 1 (orthographic)
    u: Any  # Math MULTIPLY_ADD: px * scale * fit_x + 0.5 - shift_x * fit_x
    v: Any

    def set(self, params: ViewParams, camera: Any = None, space_scale: float = 1.0) -> None:
        if self.coordinates is not None:
            self.coordinates.object = camera
        self.depth.inputs[1].default_value = 0.0 if params.ortho else -1.0
        self.depth.inputs[2].default_value = 1.0 if params.ortho else 0.0
        # an orthographic camera's object space is in units of its own scale
        scale = params.scale * (space_scale if params.ortho else 1.0)
        self.u.inputs[1].default_value = scale * params.fit_x
        self.u.inputs[2].default_value = 0.5 - params.shift_x * params.fit_x
        self.v.inputs[1].default_value = scale * params.fit_y
        self.v.inputs[2].default_value = 0.5 - params.shift_y * params.fit_y


def _math(nodes: Any, links: Any, operation: str, a: Any, b: Any = None, c: Any = None) -> Any:
    node = nodes.new("ShaderNodeMath")
    node.operation = operation
    node.use_clamp = False
    for index, value in enumerate((a, b, c)):
        if value is None:
            continue
        if isinstance(value, float | int):
            node.inputs[index].default_value = float(value)
        else:
            links.new(value, node.inputs[index])
    return node


def _texture(tree: Any, image: Any, vector: Any) -> Any:
    texture = tree.nodes.new("ShaderNodeTexImage")
    texture.image = image
    texture.interpolation = "Linear"
    texture.extension = "EXTEND"  # outside the painting's frame (seen in mirrors): its border
    tree.links.new(vector, texture.inputs["Vector"])
    return texture


def _project(tree: Any, position: Any, coordinates: Any = None) -> tuple[Any, ProjectionNodes]:
    """The (u, v, 0) socket of a camera-space ``position`` socket (camera.py's formula)."""
    nodes, links = tree.nodes, tree.links
    xyz = nodes.new("ShaderNodeSeparateXYZ")
    links.new(position, xyz.inputs[0])
    depth = _math(nodes, links, "MULTIPLY_ADD", xyz.outputs["Z"], -1.0, 0.0)
    px = _math(nodes, links, "DIVIDE", xyz.outputs["X"], depth.outputs[0])
    py = _math(nodes, links, "DIVIDE", xyz.outputs["Y"], depth.outputs[0])
    u = _math(nodes, links, "MULTIPLY_ADD", px.outputs[0], 1.0, 0.5)
    v = _math(nodes, links, "MULTIPLY_ADD", py.outputs[0], 1.0, 0.5)
    uv = nodes.new("ShaderNodeCombineXYZ")
    links.new(u.outputs[0], uv.inputs[0])
    links.new(v.outputs[0], uv.inputs[1])
    return uv.outputs[0], ProjectionNodes(coordinates, depth, u, v)


def projected_texture(tree: Any, image: Any, sticky: bool) -> tuple[Any, ProjectionNodes]:
    """An Image Texture node sampling ``image`` at the projected (u, v), and the nodes to set."""
    if sticky:
        source = tree.nodes.new("ShaderNodeAttribute")
        source.attribute_type = "GEOMETRY"
        source.attribute_name = REST_ATTRIBUTE
        position, coordinates = source.outputs["Vector"], None
    else:
        coordinates = tree.nodes.new("ShaderNodeTexCoord")
        position = coordinates.outputs["Object"]
    uv, projection = _project(tree, position, coordinates)
    return _texture(tree, image, uv), projection


def _mix(tree: Any, factor: Any, a: Any, b: Any) -> Any:
    mix = tree.nodes.new("ShaderNodeMixShader")
    if isinstance(factor, float):
        mix.inputs[0].default_value = factor
    else:
        tree.links.new(factor, mix.inputs[0])
    tree.links.new(a, mix.inputs[1])
    tree.links.new(b, mix.inputs[2])
    return mix.outputs[0]


def surface(tree: Any, base: Any, look: Look) -> Any:
    """``base`` with the object's mirror and refraction mixed in (the module's formula)."""
    shader = base
    if look.reflection > 0.0 or look.fresnel:
        mirror = tree.nodes.new("ShaderNodeBsdfGlossy")
        compat.sharp(mirror)
        mirror.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        if look.fresnel:
            fresnel = tree.nodes.new("ShaderNodeFresnel")
            fresnel.inputs["IOR"].default_value = look.ior
            factor: Any = fresnel.outputs[0]
        else:
            factor = look.reflection
        shader = _mix(tree, factor, shader, mirror.outputs[0])
    if look.transmission > 0.0:
        refraction = tree.nodes.new("ShaderNodeBsdfRefraction")
        compat.sharp(refraction)
        refraction.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        refraction.inputs["IOR"].default_value = look.ior
        shader = _mix(tree, look.transmission, shader, refraction.outputs[0])
    return shader


def _new_material(name: str) -> tuple[Any, Any]:
    material = bpy.data.materials.new(name)
    material.use_nodes = True
    tree = material.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    compat.material_refraction(material)
    return material, tree


def _finish(tree: Any, shader: Any) -> None:
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    output.target = "ALL"
    tree.links.new(shader, output.inputs["Surface"])


def painting_material(name: str, image: Any, look: Look, sticky: bool) -> tuple[Any, ProjectionNodes]:
    """A T pass's surface: the projected painting emitted (strength 1) with the mirror and refraction."""
    material, tree = _new_material(name)
    texture, projection = projected_texture(tree, image, sticky)
    emission = tree.nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = 1.0
    tree.links.new(texture.outputs["Color"], emission.inputs["Color"])
    _finish(tree, surface(tree, emission.outputs[0], look))
    return material, projection


def weight_material(name: str, look: Look) -> Any:
    """A W pass's surface: a Diffuse BSDF of the object's colour with the mirror and refraction."""
    material, tree = _new_material(name)
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (*look.colour, 1.0)
    diffuse.inputs["Roughness"].default_value = 0.0  # Lambert
    _finish(tree, surface(tree, diffuse.outputs[0], look))
    return material


@dataclass
class Backdrop:
    """The T passes' world and the nodes that follow the render camera."""

    world: Any
    rows: list[Any]  # Vector Math dot products: a world direction's camera-space x, y, z
    projection: ProjectionNodes | None
    in_front: Any  # Math: 1 where the direction is in front of a perspective camera, else 0

    def set(self, params: ViewParams, camera: Any) -> None:
        if self.projection is None:
            return
        rotation = camera.matrix_world.to_3x3().normalized()
        for index, node in enumerate(self.rows):
            node.inputs[1].default_value = rotation.col[index]  # the camera's axis in the world
        self.projection.set(params)
        self.in_front.inputs[1].default_value = 0.0 if params.ortho else 1.0


def backdrop_world(image: Any | None) -> Backdrop:
    """The T passes' world: the painting as a backdrop at infinity in the render camera's space.

    Camera rays see the painting at their pixel (Window coordinates: the pixel's place in the
    frame). Other rays (a mirror's, a refraction's) see the painting where their direction
    projects into a perspective render camera (Generated coordinates are a world ray's direction),
    clamped to its border outside the frame, and black behind the camera or with an
    orthographic one; the world lights nothing (it is not sampled as a light). Without a painting
    (the transparent backdrop) the world is black."""
    world = compat.black_world("bary_backdrop")
    tree = world.node_tree
    if image is None:
        compat.world_background_only(world)
        return Backdrop(world, [], None, None)
    output = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputWorld")
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    at_pixel = tree.nodes.new("ShaderNodeBackground")
    tree.links.new(_texture(tree, image, coordinates.outputs["Window"]).outputs["Color"], at_pixel.inputs["Color"])
    rows = []
    for _ in range(3):
        dot = tree.nodes.new("ShaderNodeVectorMath")
        dot.operation = "DOT_PRODUCT"
        tree.links.new(coordinates.outputs["Generated"], dot.inputs[0])
        rows.append(dot)
    local = tree.nodes.new("ShaderNodeCombineXYZ")
    for index, dot in enumerate(rows):
        tree.links.new(dot.outputs["Value"], local.inputs[index])
    uv, projection = _project(tree, local.outputs[0])
    behind = _math(tree.nodes, tree.links, "LESS_THAN", rows[2].outputs["Value"], 0.0)  # looking down -Z
    in_front = _math(tree.nodes, tree.links, "MULTIPLY", behind.outputs[0], 1.0)
    along = tree.nodes.new("ShaderNodeBackground")
    tree.links.new(_texture(tree, image, uv).outputs["Color"], along.inputs["Color"])
    tree.links.new(in_front.outputs[0], along.inputs["Strength"])
    path = tree.nodes.new("ShaderNodeLightPath")
    tree.links.new(
        _mix(tree, path.outputs["Is Camera Ray"], along.outputs[0], at_pixel.outputs[0]), output.inputs["Surface"]
    )
    compat.world_background_only(world)
    return Backdrop(world, rows, projection, in_front)
