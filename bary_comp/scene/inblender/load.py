"""The scene: a .blend opened, or a glTF, OBJ, FBX or USD file imported into an empty scene.

The scene file is never given on Blender's command line: opening it here turns "Blender cannot
read it" into an error naming the file (exit 2) instead of a Blender that quits on its own.
"""

from __future__ import annotations

import json
import os
from typing import Any

import bpy

from . import compat
from .errors import SceneError
from .protocol import SCENE_SUFFIXES

USD_SUFFIXES = (".usd", ".usda", ".usdc", ".usdz")


def _import(path: str, suffix: str) -> None:
    if suffix in (".glb", ".gltf"):
        compat.prepare_gltf_import(path)
        bpy.ops.import_scene.gltf(filepath=path)
    elif suffix == ".obj":
        compat.obj_import(path)
    elif suffix == ".fbx":
        compat.fbx_import(path)
    elif suffix in USD_SUFFIXES:
        if not compat.has_usd():
            raise SceneError(
                f"this Blender ({compat.VERSION_STRING}) was built without USD (Debian's blender package has none); "
                "use the bpy wheel (bary-comp scene --setup) or an official Blender build, or export the scene as glTF",
                path=path,
            )
        bpy.ops.wm.usd_import(filepath=path)


def open_scene(path: str) -> Any:
    """Open or import ``path``; the scene to render (the file's active scene)."""
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in SCENE_SUFFIXES:
        raise SceneError(f"a scene must be one of {', '.join(SCENE_SUFFIXES)}, not {suffix or 'no suffix'}", path=path)
    if not os.path.isfile(path):
        raise SceneError("no such scene file", path=path)
    try:
        if suffix == ".blend":
            bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
        else:
            bpy.ops.wm.read_factory_settings(use_empty=True)
            _import(path, suffix)
    except RuntimeError as exc:
        text = str(exc).strip().removeprefix("Error:").strip()
        raise SceneError(f"Blender cannot read it: {text.splitlines()[0] if text else exc!r}", path=path) from None
    scene = bpy.context.scene
    if scene.camera is None and suffix != ".blend":
        cameras = sorted((o for o in scene.objects if o.type == "CAMERA"), key=lambda o: o.name)
        if cameras:
            scene.camera = cameras[0]  # an imported file's first camera renders, as the importers leave none active
    if suffix != ".blend":
        _stated_resolution(scene)
    return scene


def _stated_resolution(scene: Any) -> None:
    """glTF has no resolution: a proxy states its own (``bary_resolution`` in the extras of its
    scene and its camera, which the importer makes custom properties), the painting's size."""
    holders = [scene, *(o for o in scene.objects if o.type == "CAMERA")]
    for holder in holders:
        value = holder.get("bary_resolution")
        try:
            width, height = (int(v) for v in value)
        except (TypeError, ValueError):
            continue
        if width > 0 and height > 0:
            scene.render.resolution_x, scene.render.resolution_y = width, height
            scene.render.resolution_percentage = 100
            return


def source_files(path: str) -> list[str]:
    """Every file the scene was read from, the scene first: linked libraries, images, a .gltf's
    buffers, an .obj's material libraries. The outside keys its describe cache on them."""
    files = {os.path.abspath(path)}
    for library in bpy.data.libraries:
        files.add(os.path.abspath(bpy.path.abspath(library.filepath)))
    for image in bpy.data.images:
        if image.source in ("FILE", "SEQUENCE", "TILED") and image.filepath and image.packed_file is None:
            files.add(os.path.abspath(bpy.path.abspath(image.filepath, library=image.library)))
    folder = os.path.dirname(os.path.abspath(path))
    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".gltf":
        files.update(os.path.join(folder, uri) for uri in _gltf_uris(path))
    elif suffix == ".obj":
        files.update(os.path.join(folder, name) for name in _obj_libraries(path))
    scene = os.path.abspath(path)
    return [scene] + sorted(f for f in files - {scene} if os.path.isfile(f))


def _gltf_uris(path: str) -> list[str]:
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except (OSError, ValueError):
        return []
    uris = [item.get("uri", "") for key in ("buffers", "images") for item in data.get(key, [])]
    return [u for u in uris if u and not u.startswith("data:")]


def _obj_libraries(path: str) -> list[str]:
    try:
        with open(path, encoding="utf-8", errors="replace") as handle:
            return [line.split(None, 1)[1].strip() for line in handle if line.startswith("mtllib ") and " " in line]
    except OSError:
        return []
