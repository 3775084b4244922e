"""Runs inside Blender (3.4 or later), never imported by bary-comp: imports a proxy's glTF into
an empty scene, sets the render resolution and camera the proxy names, and saves a .blend.

    blender -b --factory-startup --python-exit-code 3 --python blender_script.py -- IN.glb OUT.blend

Exit 0 when saved; 2 when the file is not a proxy (no camera named Camera, no resolution);
3 (Blender's --python-exit-code) on any other failure.
"""

import os
import sys

import bpy


def _arguments() -> list[str]:
    argv = sys.argv
    return argv[argv.index("--") + 1 :] if "--" in argv else []


def import_proxy(path: str) -> None:
    """Import the glTF into an empty scene; its camera becomes the scene's, at its resolution."""
    if bpy.app.version < (3, 6, 0):
        import numpy

        # Blender 3.4's glTF importer still calls numpy.bool, which numpy 1.24 removed.
        if not hasattr(numpy, "bool"):
            setattr(numpy, "bool", bool)  # noqa: B010 - numpy's stubs type numpy.bool as a class
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    scene = bpy.context.scene
    camera = bpy.data.objects.get("Camera")
    if camera is None or camera.type != "CAMERA":
        print(f"bary-comp: {path}: no camera named Camera", file=sys.stderr)
        sys.exit(2)
    resolution = camera.get("bary_resolution")
    if resolution is None or len(resolution) != 2:
        print(f"bary-comp: {path}: the camera has no bary_resolution", file=sys.stderr)
        sys.exit(2)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = int(resolution[0]), int(resolution[1])
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = scene.render.pixel_aspect_y = 1.0


def main() -> None:
    source, target = _arguments()[:2]
    import_proxy(os.path.abspath(source))
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(target), check_existing=False, compress=True)


if __name__ == "__main__":
    main()
