"""Build the sample's proxy scene in Blender: a few objects on a mirror floor under a moving sun.

Run in Blender 3.4+ (Debian's) or the bpy wheel (5.0); both build the same scene:

    blender --background --factory-startup --python sample_sequences/scene/make_scene.py -- --out sample_sequences/scene
    python sample_sequences/scene/make_scene.py --out sample_sequences/scene      # a Python with bpy

It writes ``still-life.blend`` (saved by Blender 3.4 it opens in 5.0 too) and ``layout.png``, the
camera's view of the objects in flat colours, from which ``paint.py`` paints the two paintings.

The scene: a floor (``bary_reflection`` 0.5: a half mirror), a sphere, a cube, a cylinder and a
glass slab (``bary_transmission`` 0.85, ``bary_ior`` 1.45), seen by one camera at 480x270; a sun
of strength pi (a white surface facing it has W = 1) that sweeps from the left to the right over
frames 1-24; a dim grey world (W_world with ``--lights separate``).
"""

from __future__ import annotations

import math
import os
import sys

import bpy

RESOLUTION = (480, 270)
FRAMES = (1, 24)
#: Flat colours of the layout (the painter's guide), per object; the floor's is the ground's.
LAYOUT = {
    "Floor": (0.42, 0.40, 0.36),
    "Sphere": (0.80, 0.30, 0.20),
    "Cube": (0.25, 0.45, 0.75),
    "Cylinder": (0.85, 0.70, 0.25),
    "Glass": (0.55, 0.80, 0.78),
}


def _out() -> str:
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    return os.path.abspath(argv[argv.index("--out") + 1]) if "--out" in argv else os.path.dirname(__file__)


def _empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = RESOLUTION
    scene.render.resolution_percentage = 100
    scene.frame_start, scene.frame_end = FRAMES
    scene.render.fps = 24
    return scene


def _add(kind: str, name: str, location, **kw):
    getattr(bpy.ops.mesh, f"primitive_{kind}_add")(location=location, **kw)
    obj = bpy.context.active_object
    obj.name = name
    obj.data.name = name
    obj.color = (*LAYOUT[name], 1.0)
    return obj


def build():
    scene = _empty_scene()
    floor = _add("plane", "Floor", (0.0, 0.0, 0.0), size=12.0)
    floor["bary_reflection"] = 0.5
    sphere = _add("uv_sphere", "Sphere", (-1.6, 0.4, 0.8), radius=0.8, segments=48, ring_count=24)
    for polygon in sphere.data.polygons:
        polygon.use_smooth = True
    cube = _add("cube", "Cube", (0.5, 1.2, 0.6), size=1.2)
    cube.rotation_euler = (0.0, 0.0, math.radians(30))
    cylinder = _add("cylinder", "Cylinder", (1.9, -0.2, 0.55), radius=0.45, depth=1.1, vertices=48)
    for polygon in cylinder.data.polygons:
        if abs(polygon.normal.z) < 0.5:
            polygon.use_smooth = True
    glass = _add("cube", "Glass", (0.0, -1.3, 0.5), size=1.0)
    glass.scale = (0.9, 0.08, 0.5)
    glass["bary_transmission"] = 0.85
    glass["bary_ior"] = 1.45

    bpy.ops.object.camera_add(location=(0.0, -7.5, 3.2))
    camera = bpy.context.active_object
    camera.name = "Camera"
    camera.data.lens = 35.0
    target = bpy.data.objects.new("Target", None)
    target.location = (0.0, 0.3, 0.5)
    scene.collection.objects.link(target)
    track = camera.constraints.new("TRACK_TO")
    track.target = target
    track.track_axis, track.up_axis = "TRACK_NEGATIVE_Z", "UP_Y"
    scene.camera = camera

    sun_data = bpy.data.lights.new("Sun", "SUN")
    sun_data.energy = math.pi  # W = 1 on a white surface facing it
    sun_data.angle = math.radians(3.0)
    sun = bpy.data.objects.new("Sun", sun_data)
    scene.collection.objects.link(sun)
    bpy.context.preferences.edit.keyframe_new_interpolation_type = "LINEAR"  # a steady sweep
    for frame, azimuth in ((FRAMES[0], -70.0), (FRAMES[1], 70.0)):
        sun.rotation_euler = (math.radians(50.0), 0.0, math.radians(azimuth))
        sun.keyframe_insert("rotation_euler", frame=frame)

    world = bpy.data.worlds.new("World")
    world.use_nodes = True
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (0.06, 0.06, 0.07, 1.0)
    background.inputs["Strength"].default_value = 1.0
    scene.world = world
    return scene


def render_layout(scene, path: str) -> None:
    """The camera's view in the objects' flat colours (Workbench: no noise, the same every run)."""
    scene.render.engine = "BLENDER_WORKBENCH"
    shading = scene.display.shading
    shading.light = "FLAT"
    shading.color_type = "OBJECT"
    shading.show_shadows = False
    shading.show_cavity = False
    scene.display.render_aa = "8"
    scene.view_settings.view_transform = "Standard"
    scene.render.film_transparent = False
    scene.world.color = LAYOUT["Floor"]
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.filepath = path
    scene.frame_set(FRAMES[0])
    bpy.ops.render.render(write_still=True)


def main() -> None:
    out = _out()
    os.makedirs(out, exist_ok=True)
    scene = build()
    blend = os.path.join(out, "still-life.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend, compress=True)
    render_layout(scene, os.path.join(out, "layout.png"))
    print(f"make_scene: wrote {blend} and layout.png")


if __name__ == "__main__":
    main()
