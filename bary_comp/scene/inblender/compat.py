"""Every difference between the Blenders the scene stage supports (3.4 and 5.0) in one module.

The rest of the package asks this module instead of testing ``bpy.app.version``: the compositor's
node tree (``scene.node_tree`` in 3.x, a ``compositing_node_group`` in 5.0), the File Output node
(``base_path`` and file slots in 3.x; ``directory``, ``file_name`` and items in 5.0, whose image
formats need ``media_type``), adding images in the compositor (MixRGB in 3.x, the shared Mix node
in 5.0), the sharp Glossy and Refraction distributions (``SHARP`` in 3.x; 4.0 dropped it, and GGX
at roughness 0 is the same perfect mirror), colour-space names (``Linear`` in 3.4, ``Linear
Rec.709`` in 5.0), EEVEE's engine id (``BLENDER_EEVEE_NEXT`` in 4.2-4.4), the 5.0 working space and
white balance, custom normals (``calc_normals_split`` in 3.x, ``corner_normals`` in 4.1+) and auto smooth (3.x), the glTF
importer's ``numpy.bool`` under 3.4 and whether the build has USD.

The Principled BSDF, whose inputs 4.0 renamed, is not used: the passes' materials are built from
Emission, Diffuse, Glossy and Refraction BSDFs, whose input names both versions share.
"""

from __future__ import annotations

from array import array
from typing import Any

import bpy

from .errors import SceneError

VERSION: tuple[int, int, int] = tuple(bpy.app.version)
VERSION_STRING = ".".join(str(part) for part in VERSION)

# bary-comp's colour-space names (the OCIO studio config's, and the short ones of the protocol)
# for the three spaces a painting is in; any name Blender's own config has is taken as it is.
_SPACES = {
    "srgb": "sRGB",
    "srgb encoded rec.709 (srgb)": "sRGB",
    "srgb_tx": "sRGB",
    "linear": "LINEAR",
    "linear rec.709": "LINEAR",
    "linear rec.709 (srgb)": "LINEAR",
    "lin_rec709": "LINEAR",
    "lin_srgb": "LINEAR",
    "scene_linear": "LINEAR",
    "non-color": "Non-Color",
    "raw": "Non-Color",
    "data": "Non-Color",
}


def blender_colourspaces() -> list[str]:
    image = bpy.data.images.new("bary_probe", 1, 1)
    try:
        items = image.colorspace_settings.bl_rna.properties["name"].enum_items
        return [item.name for item in items]
    finally:
        bpy.data.images.remove(image)


def linear_space_name() -> str:
    """The scene-linear Rec.709 space: ``Linear`` (3.x), ``Linear Rec.709`` (4.0+)."""
    return "Linear" if VERSION < (4, 0, 0) else "Linear Rec.709"


def colourspace(name: str, *, path: str) -> str:
    """Blender's name for the painting colour space ``name`` (a protocol name or Blender's own)."""
    known = blender_colourspaces()
    if name in known:
        return name
    mapped = _SPACES.get(name.strip().lower())
    if mapped == "LINEAR":
        mapped = linear_space_name()
    if mapped is None or mapped not in known:
        raise SceneError(
            f"colour space {name!r} is not one this Blender ({VERSION_STRING}) knows; "
            f"use sRGB, Linear, Non-Color or one of: {', '.join(known)}",
            path=path,
        )
    return mapped


# --- engines ---------------------------------------------------------------------------------


def engine_id(engine: str) -> str:
    """``CYCLES``, or this version's EEVEE id (``BLENDER_EEVEE``; ``BLENDER_EEVEE_NEXT`` in 4.2-4.4)."""
    if engine == "cycles":
        return "CYCLES"
    return "BLENDER_EEVEE_NEXT" if (4, 2, 0) <= VERSION < (5, 0, 0) else "BLENDER_EEVEE"


def eevee_settings(scene: Any, samples: int) -> None:
    """EEVEE's samples and its screen-space reflections and refractions (a preview only)."""
    eevee = scene.eevee
    eevee.taa_render_samples = samples
    if hasattr(eevee, "use_ssr"):  # 3.x
        eevee.use_ssr = True
        eevee.use_ssr_refraction = True
        eevee.use_bloom = False
    if hasattr(eevee, "use_raytracing"):  # 4.2+
        eevee.use_raytracing = True


def material_refraction(material: Any) -> None:
    """EEVEE draws a refracting material only when asked (3.x blend settings)."""
    if hasattr(material, "use_screen_refraction"):
        material.use_screen_refraction = True
    if hasattr(material, "blend_method") and VERSION < (4, 2, 0):
        material.blend_method = "OPAQUE"


def denoiser_off(scene: Any) -> None:
    """Blender's denoisers off: Debian's 3.4 has no OpenImageDenoise and fails a render asking for it."""
    cycles = scene.cycles
    cycles.use_denoising = False
    cycles.use_preview_denoising = False
    for layer in scene.view_layers:
        if hasattr(layer, "cycles") and hasattr(layer.cycles, "denoising_store_passes"):
            layer.cycles.denoising_store_passes = False


def scene_linear_output(scene: Any) -> None:
    """Scene-linear Rec.709 values, with no view transform, look or white balance on the way.

    EXR files are written scene-linear whatever the view transform; it is set to Standard anyway,
    so nothing Filmic or AgX is baked into anything else Blender writes. 5.0 files have a working
    space of their own: the passes are always made in Linear Rec.709.
    """
    view = scene.view_settings
    view.view_transform = "Standard"
    view.look = "None"
    view.exposure = 0.0
    view.gamma = 1.0
    view.use_curve_mapping = False
    if hasattr(view, "use_white_balance"):
        view.use_white_balance = False
    spaces = getattr(bpy.data, "colorspace", None)
    if spaces is not None and spaces.working_space != "Linear Rec.709":
        spaces.working_space = "Linear Rec.709"


def working_space() -> str:
    spaces = getattr(bpy.data, "colorspace", None)
    return spaces.working_space if spaces is not None else linear_space_name()


# --- shader nodes ----------------------------------------------------------------------------


def sharp(node: Any) -> None:
    """A perfect mirror or refraction: ``SHARP`` where it exists, else GGX at roughness 0."""
    items = {item.identifier for item in node.bl_rna.properties["distribution"].enum_items}
    node.distribution = "SHARP" if "SHARP" in items else "GGX"
    node.inputs["Roughness"].default_value = 0.0


# --- the compositor --------------------------------------------------------------------------


def compositor_tree(scene: Any) -> Any:
    """An empty compositor node tree in use for ``scene`` (the scene's own is replaced: the passes
    must carry nothing of a user's compositing)."""
    scene.render.use_compositing = True
    scene.render.use_sequencer = False
    if hasattr(scene, "compositing_node_group"):  # 5.0
        tree = bpy.data.node_groups.new("bary_compositor", "CompositorNodeTree")
        scene.compositing_node_group = tree
        return tree
    scene.use_nodes = True
    tree = scene.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    return tree


def exr_format(fmt: Any, *, alpha: bool) -> None:
    """Single-layer OpenEXR, half float, ZIP, RGB or RGBA (5.0: ``media_type`` first)."""
    if hasattr(fmt, "media_type"):
        fmt.media_type = "IMAGE"
    fmt.file_format = "OPEN_EXR"
    fmt.color_depth = "16"
    fmt.exr_codec = "ZIP"
    fmt.color_mode = "RGBA" if alpha else "RGB"
    if hasattr(fmt, "use_zbuffer"):
        fmt.use_zbuffer = False
    if hasattr(fmt, "use_preview"):
        fmt.use_preview = False


def file_output(tree: Any, directory: str, alpha: bool) -> Any:
    """A File Output node writing one EXR into ``directory``; its one input is ``inputs[0]``."""
    node = tree.nodes.new("CompositorNodeOutputFile")
    exr_format(node.format, alpha=alpha)
    if hasattr(node, "file_output_items"):  # 5.0
        node.directory = directory
        node.file_output_items.new("RGBA", "")
    else:
        node.base_path = directory
    return node


def set_file_name(node: Any, name: str) -> None:
    """The file name the node writes next (``#`` runs are the frame number; ``.exr`` is added)."""
    if hasattr(node, "file_output_items"):
        node.file_name = name
    else:
        node.file_slots[0].path = name


def add_images(tree: Any, a: Any, b: Any) -> Any:
    """The output socket of ``a + b`` (float, unclamped)."""
    if VERSION < (5, 0, 0):
        node = tree.nodes.new("CompositorNodeMixRGB")
        node.blend_type = "ADD"
        node.use_clamp = False
        node.inputs[0].default_value = 1.0
        tree.links.new(a, node.inputs[1])
        tree.links.new(b, node.inputs[2])
        return node.outputs[0]
    node = tree.nodes.new("ShaderNodeMix")
    node.data_type = "RGBA"
    node.blend_type = "ADD"
    node.clamp_result = False
    node.clamp_factor = False
    inputs = {socket.identifier: socket for socket in node.inputs}  # several inputs share a name
    inputs["Factor_Float"].default_value = 1.0
    tree.links.new(a, inputs["A_Color"])
    tree.links.new(b, inputs["B_Color"])
    return next(socket for socket in node.outputs if socket.identifier == "Result_Color")


# --- light groups ----------------------------------------------------------------------------


def has_light_groups() -> bool:
    return "lightgroups" in bpy.types.ViewLayer.bl_rna.properties


def add_light_group(view_layer: Any, name: str) -> str:
    group = view_layer.lightgroups.add(name=name)
    return group.name


def light_group_socket(name: str) -> str:
    """The Render Layers node's output of a light group."""
    return "Combined_" + name


# --- meshes ----------------------------------------------------------------------------------


def shading_parts(mesh: Any) -> list[array[Any]]:
    """What a mesh's shading normals follow besides its positions and corners: smooth faces, sharp
    edges, 3.x's auto smooth and any custom normals.

    The normals themselves are not hashed: 3.4 computes corner normals in threads and their last
    bits change from one call to the next (up to 6e-8 on the sample's sphere), so a still mesh
    would key a new render every frame. Custom normals are data, hashed rounded to 1/1024."""
    smooth = array("b", bytes(len(mesh.polygons)))
    mesh.polygons.foreach_get("use_smooth", smooth)
    sharp = array("b", bytes(len(mesh.edges)))
    mesh.edges.foreach_get("use_edge_sharp", sharp)
    edges = array("i", bytes(4 * 2 * len(mesh.edges)))
    mesh.edges.foreach_get("vertices", edges)
    auto = array("f", [float(getattr(mesh, "use_auto_smooth", False)), getattr(mesh, "auto_smooth_angle", 0.0)])
    parts: list[array[Any]] = [smooth, sharp, edges, auto]
    if mesh.has_custom_normals:
        normals = array("f", bytes(4 * 3 * len(mesh.loops)))
        if hasattr(mesh, "corner_normals"):  # 4.1+
            mesh.corner_normals.foreach_get("vector", normals)
        else:
            mesh.calc_normals_split()
            mesh.loops.foreach_get("normal", normals)
        parts.append(array("i", (round(n * 1024.0) for n in normals)))
    return parts


# --- importers -------------------------------------------------------------------------------


def has_usd() -> bool:
    try:
        bpy.ops.wm.usd_import.get_rna_type()
    except (AttributeError, KeyError):
        return False
    return True


def prepare_gltf_import(path: str) -> None:
    """3.4's glTF importer needs numpy and calls ``numpy.bool``, which numpy 1.24 removed."""
    try:
        import numpy
    except ImportError:
        raise SceneError(
            f"Blender {VERSION_STRING}'s glTF importer needs numpy in Blender's Python "
            "(Debian: apt-get install python3-numpy)",
            path=path,
        ) from None
    if VERSION < (4, 0, 0) and not hasattr(numpy, "bool"):
        setattr(numpy, "bool", bool)  # noqa: B010 - numpy's own stubs know no such name


def obj_import(path: str) -> None:
    bpy.ops.wm.obj_import(filepath=path)


def fbx_import(path: str) -> None:
    bpy.ops.import_scene.fbx(filepath=path)


def black_world(name: str) -> Any:
    """A world that is black to every ray. A new world is not black everywhere: 5.0 gives it
    nodes (a grey Background) that its ``color`` does not control."""
    world = bpy.data.worlds.new(name)
    world.color = (0.0, 0.0, 0.0)
    if hasattr(world, "use_nodes"):
        world.use_nodes = True
    tree = world.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    background = tree.nodes.new("ShaderNodeBackground")
    background.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    background.inputs["Strength"].default_value = 0.0
    output = tree.nodes.new("ShaderNodeOutputWorld")
    tree.links.new(background.outputs[0], output.inputs["Surface"])
    return world


def world_background_only(world: Any) -> None:
    """The world is not sampled as a light (it is black to every ray but camera rays)."""
    if hasattr(world, "cycles") and hasattr(world.cycles, "sampling_method"):
        world.cycles.sampling_method = "NONE"
