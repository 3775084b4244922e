"""Render the small Cycles scene of the denoise benchmark (run inside Blender).

    blender -b --factory-startup -P benchmarks/cycles_scene.py -- OUT_DIR

writes, 160x90, frames 1-8, EXR half ZIP, scene-linear Rec.709:

- ``OUT_DIR/W16/w.####.exr`` and ``OUT_DIR/W1024/w.####.exr``: the lit render (white diffuse
  objects on a grey floor, a fixed area light and a point light that sweeps across the scene,
  one sphere rolling) at 16 and at 1024 samples per pixel, no denoiser, no adaptive sampling,
  the sampling seed animated (so the noise changes every frame, as in production);
- ``OUT_DIR/T0/t0.####.exr`` and ``OUT_DIR/T1/t1.####.exr``: the "paintings", flat emission
  colours per object with a checker on the floor and stripes on the box (noise-free at 16 samples:
  pure emission has nothing to sample but the pixel footprint), darker and bluer in T0.

Made with Debian's blender 3.4.1 (``apt-get install -y blender``), CPU.
"""

import sys
from pathlib import Path

import bpy

OUT = Path(sys.argv[sys.argv.index("--") + 1]).resolve()
FRAMES = 8


def reset() -> bpy.types.Scene:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.use_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.use_animated_seed = True
    scene.cycles.seed = 7
    scene.render.resolution_x, scene.render.resolution_y = 160, 90
    scene.render.resolution_percentage = 100
    scene.frame_start, scene.frame_end = 1, FRAMES
    scene.view_settings.view_transform = "Standard"
    s = scene.render.image_settings
    s.file_format, s.color_depth, s.exr_codec, s.color_mode = "OPEN_EXR", "16", "ZIP", "RGB"
    world = bpy.data.worlds.new("world")
    world.color = (0.0, 0.0, 0.0)
    scene.world = world
    return scene


def material(name: str, kind: str, colour=(0.8, 0.8, 0.8), pattern: str = "") -> bpy.types.Material:
    """``diffuse``: plain diffuse; ``emission``: flat colour (times a pattern, if any)."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    if kind == "diffuse":
        shader = nodes.new("ShaderNodeBsdfDiffuse")
        shader.inputs["Color"].default_value = (*colour, 1.0)
    else:
        shader = nodes.new("ShaderNodeEmission")
        shader.inputs["Color"].default_value = (*colour, 1.0)
        if pattern:
            tex = nodes.new("ShaderNodeTexChecker" if pattern == "checker" else "ShaderNodeTexWave")
            if pattern == "checker":
                tex.inputs["Scale"].default_value = 6.0
                tex.inputs["Color1"].default_value = (*colour, 1.0)
                tex.inputs["Color2"].default_value = (*(0.35 * c for c in colour), 1.0)
                links.new(tex.outputs["Color"], shader.inputs["Color"])
            else:
                tex.inputs["Scale"].default_value = 3.0
                ramp = nodes.new("ShaderNodeMath")
                ramp.operation = "GREATER_THAN"
                ramp.inputs[1].default_value = 0.5
                links.new(tex.outputs["Fac"], ramp.inputs[0])
                mix = nodes.new("ShaderNodeMixRGB")
                mix.inputs["Color1"].default_value = (*(0.3 * c for c in colour), 1.0)
                mix.inputs["Color2"].default_value = (*colour, 1.0)
                links.new(ramp.outputs["Value"], mix.inputs["Fac"])
                links.new(mix.outputs["Color"], shader.inputs["Color"])
    links.new(shader.outputs[0], out.inputs["Surface"])
    return mat


def build(scene, pass_name: str) -> None:
    """The same geometry for every pass; ``pass_name`` picks the materials and the lights."""
    objs = []
    bpy.ops.mesh.primitive_plane_add(size=12, location=(0, 0, 0))
    objs.append(("floor", bpy.context.object, "checker"))
    bpy.ops.mesh.primitive_cube_add(size=1.4, location=(-1.6, 0.4, 0.7), rotation=(0, 0, 0.5))
    objs.append(("box", bpy.context.object, "stripes"))
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.7, location=(0.6, -0.4, 0.7), segments=48, ring_count=24)
    sphere = bpy.context.object
    objs.append(("sphere", sphere, ""))
    bpy.ops.mesh.primitive_cylinder_add(radius=0.45, depth=1.8, location=(2.1, 0.9, 0.9))
    objs.append(("cylinder", bpy.context.object, ""))
    bpy.ops.object.shade_smooth()
    # The sphere rolls to the right over the 8 frames (something for the optical flow to follow).
    sphere.location.x = 0.2
    sphere.keyframe_insert("location", frame=1)
    sphere.location.x = 1.0
    sphere.keyframe_insert("location", frame=FRAMES)
    colours = {
        "floor": (0.9, 0.75, 0.4),
        "box": (0.8, 0.2, 0.15),
        "sphere": (0.2, 0.6, 0.3),
        "cylinder": (0.3, 0.35, 0.85),
    }
    for name, obj, pattern in objs:
        if pass_name == "W":
            grey = 0.5 if name == "floor" else 0.8
            mat = material(f"{name}_w", "diffuse", (grey, grey, grey))
        else:
            c = colours[name]
            if pass_name == "T0":  # the shadow painting: darker and bluer
                c = (0.35 * c[0], 0.4 * c[1], 0.3 + 0.5 * c[2])
            mat = material(f"{name}_{pass_name}", "emission", c, pattern)
        obj.data.materials.append(mat)
    bpy.ops.object.camera_add(location=(0.0, -7.5, 4.2), rotation=(1.08, 0.0, 0.0))
    scene.camera = bpy.context.object
    if pass_name != "W":
        return
    bpy.ops.object.light_add(type="AREA", location=(-3.0, -3.0, 5.0), rotation=(0.6, -0.5, 0.0))
    key = bpy.context.object
    key.data.energy, key.data.size = 300.0, 2.0
    bpy.ops.object.light_add(type="POINT", location=(-3.0, -1.5, 1.6))
    moving = bpy.context.object
    moving.data.energy, moving.data.shadow_soft_size = 150.0, 0.1
    moving.keyframe_insert("location", frame=1)
    moving.location = (3.0, -1.5, 1.6)
    moving.keyframe_insert("location", frame=FRAMES)


def render(pass_name: str, samples: int, folder: str, stem: str) -> None:
    scene = reset()
    scene.cycles.samples = samples
    build(scene, pass_name)
    scene.render.filepath = str(OUT / folder / f"{stem}.####")
    bpy.ops.render.render(animation=True)


render("T0", 16, "T0", "t0")
render("T1", 16, "T1", "t1")
render("W", 16, "W16", "w")
render("W", 1024, "W1024", "w")
