"""Cycles scenes of the denoise benchmark set (run inside Blender, one pass per process).

    blender -b --factory-startup --python-exit-code 3 --python benchmarks/denoise_scenes.py -- \\
        OUT_DIR SCENE PASS [--spp N] [--seed animated|fixed] [--size 160x90] [--frames 6]

``python -m benchmarks.denoise_data`` starts these (two at a time) and skips what exists.
Writes ``OUT_DIR/SCENE/PASS/PASS.####.exr`` (frames 1..N), EXR half ZIP, scene-linear Rec.709,
through a temporary name renamed when the whole pass is done:

- ``T0``, ``T1``: the paintings, flat emission colours per object (checker, stripes, noise
  blotches), darker and bluer in T0; the world is black in both, so T0 and T1 differ on the
  objects only.
- ``W`` passes (``PASS`` such as ``W4a``: 4 samples per pixel, animated seed; ``W16f``: 16, fixed
  seed): the lit render with the scene's lights, white and grey diffuse objects and one glossy
  object (fireflies), multilayer with Blender's ``Denoising Albedo`` and ``Denoising Normal``
  passes beside ``Combined``. No denoiser (Debian's Blender 3.4 has no OIDN), no adaptive
  sampling; light paths as Blender's defaults (indirect clamp 10) except ``room`` and
  ``cellar``, which clamp nothing: fireflies as a path tracer makes them.

Scenes, each with a light that moves over the frames (``NAME-slow``: a tenth as far):

- ``stilllife``: a table and a wall, a vase, a torus, a cube and a glossy sphere; a fixed area
  light and a small point light sweeping past (sharp moving shadows).
- ``room``: an interior lit through a window by a sun that turns, and by a small lamp;
  mostly indirect light, no clamp.
- ``wall``: a bump-mapped wall and floor, a shelf and a ball, a small light grazing the wall
  as it moves (texture of W's own, which a denoiser must not take for noise).
- ``yard``: a bumpy ground, a fence of thin slats, a rolling ball; a turning sun and a blue sky.
- ``studio``: a monkey head and a cone on a glossy cyclorama, a spot light panning, a small
  bright emitter.
- ``quarry``: bright daylight on stone: a brick wall and a cobbled ground (bump from brick and
  Voronoi textures), three chipped stone blocks, a turning sun and a sky.
- ``cellar``: a dim interior lit by one small moving lamp: a clear glass ball (caustics:
  fireflies), a polished metal plate, diffuse walls; no indirect clamp.

Made with Debian's blender 3.4.1, CPU, one thread per process.
"""

import argparse
import math
import os
import sys

import bpy

SCENES = ("stilllife", "room", "wall", "yard", "studio", "quarry", "cellar")
#: ``NAME-slow``: the scene with every motion a tenth as far (a light that moves as in a shot,
#: for the temporal denoiser; the plain scenes move across the whole scene in six frames).
SLOW = 0.1
TRAVEL = [1.0]


def args():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("scene", choices=SCENES + tuple(f"{name}-slow" for name in SCENES))
    ap.add_argument("pass_name")
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--seed", choices=("animated", "fixed"), default="animated")
    ap.add_argument("--size", default="160x90")
    ap.add_argument("--frames", type=int, default=6)
    return ap.parse_args(sys.argv[sys.argv.index("--") + 1 :])


def reset(size: str, frames: int) -> bpy.types.Scene:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.use_denoising = False
    scene.cycles.use_preview_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.render.threads_mode = "FIXED"
    scene.render.threads = 1
    w, h = (int(v) for v in size.split("x"))
    scene.render.resolution_x, scene.render.resolution_y = w, h
    scene.render.resolution_percentage = 100
    scene.frame_start, scene.frame_end = 1, frames
    scene.view_settings.view_transform = "Standard"
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    scene.world = world
    return scene


def diffuse(name: str, grey: float) -> bpy.types.Material:
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (grey, grey, grey, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.8
    bsdf.inputs["Specular"].default_value = 0.3
    return mat


def glossy(name: str, roughness: float) -> bpy.types.Material:
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (0.8, 0.8, 0.8, 1.0)
    bsdf.inputs["Metallic"].default_value = 1.0
    bsdf.inputs["Roughness"].default_value = roughness
    return mat


def bumpy(name: str, grey: float, scale: float) -> bpy.types.Material:
    """Diffuse with a fine noise bump: shading detail that a denoiser should keep."""
    mat = diffuse(name, grey)
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    noise = nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = scale
    noise.inputs["Detail"].default_value = 4.0
    bump = nodes.new("ShaderNodeBump")
    bump.inputs["Strength"].default_value = 0.6
    links.new(noise.outputs["Fac"], bump.inputs["Height"])
    links.new(bump.outputs["Normal"], nodes["Principled BSDF"].inputs["Normal"])
    return mat


def bricks(name: str, grey: float) -> bpy.types.Material:
    """Diffuse with a brick bump (mortar grooves) and a fine noise on the bricks."""
    mat = diffuse(name, grey)
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    brick = nodes.new("ShaderNodeTexBrick")
    brick.inputs["Scale"].default_value = 6.0
    brick.inputs["Mortar Size"].default_value = 0.03
    noise = nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 60.0
    noise.inputs["Detail"].default_value = 3.0
    height = nodes.new("ShaderNodeMath")
    height.operation = "MULTIPLY_ADD"
    height.inputs[2].default_value = 0.0
    links.new(noise.outputs["Fac"], height.inputs[0])
    links.new(brick.outputs["Fac"], height.inputs[1])
    bump = nodes.new("ShaderNodeBump")
    bump.inputs["Strength"].default_value = 0.7
    links.new(height.outputs["Value"], bump.inputs["Height"])
    links.new(bump.outputs["Normal"], nodes["Principled BSDF"].inputs["Normal"])
    return mat


def stones(name: str, grey: float, scale: float) -> bpy.types.Material:
    """Diffuse with a Voronoi bump: cobbles or a chipped stone face."""
    mat = diffuse(name, grey)
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    cells = nodes.new("ShaderNodeTexVoronoi")
    cells.feature = "DISTANCE_TO_EDGE"
    cells.inputs["Scale"].default_value = scale
    bump = nodes.new("ShaderNodeBump")
    bump.inputs["Strength"].default_value = 0.8
    links.new(cells.outputs["Distance"], bump.inputs["Height"])
    links.new(bump.outputs["Normal"], nodes["Principled BSDF"].inputs["Normal"])
    return mat


def glass(name: str) -> bpy.types.Material:
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0
    bsdf.inputs["Transmission"].default_value = 1.0
    bsdf.inputs["IOR"].default_value = 1.45
    return mat


def emitter(name: str, strength: float) -> bpy.types.Material:
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    em = nodes.new("ShaderNodeEmission")
    em.inputs["Strength"].default_value = strength
    mat.node_tree.links.new(em.outputs[0], out.inputs["Surface"])
    return mat


def painting(name: str, colour, pattern: str) -> bpy.types.Material:
    """Flat emission ``colour`` times a pattern (``checker``, ``stripes``, ``blotch`` or none)."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    em = nodes.new("ShaderNodeEmission")
    em.inputs["Color"].default_value = (*colour, 1.0)
    dark = (*(0.35 * c for c in colour), 1.0)
    if pattern == "checker":
        tex = nodes.new("ShaderNodeTexChecker")
        tex.inputs["Scale"].default_value = 6.0
        tex.inputs["Color1"].default_value = (*colour, 1.0)
        tex.inputs["Color2"].default_value = dark
        links.new(tex.outputs["Color"], em.inputs["Color"])
    elif pattern in ("stripes", "blotch"):
        tex = nodes.new("ShaderNodeTexWave" if pattern == "stripes" else "ShaderNodeTexNoise")
        tex.inputs["Scale"].default_value = 3.0 if pattern == "stripes" else 4.0
        step = nodes.new("ShaderNodeMath")
        step.operation = "GREATER_THAN"
        step.inputs[1].default_value = 0.5
        links.new(tex.outputs["Fac"], step.inputs[0])
        mix = nodes.new("ShaderNodeMixRGB")
        mix.inputs["Color1"].default_value = dark
        mix.inputs["Color2"].default_value = (*colour, 1.0)
        links.new(step.outputs["Value"], mix.inputs["Fac"])
        links.new(mix.outputs["Color"], em.inputs["Color"])
    links.new(em.outputs[0], out.inputs["Surface"])
    return mat


def add(kind: str, **kw) -> bpy.types.Object:
    getattr(bpy.ops.mesh, f"primitive_{kind}_add")(**kw)
    return bpy.context.object


def keyframes(obj, path: str, values, frames: int) -> None:
    """``obj.<path>`` from ``values[0]`` at frame 1 to ``values[1]`` at the last frame, linear
    (a ``TRAVEL`` share of the way in a slow scene)."""
    start, end = values
    end = tuple(a + TRAVEL[0] * (b - a) for a, b in zip(start, end))
    for value, frame in zip((start, end), (1, frames)):
        setattr(obj, path, value)
        obj.keyframe_insert(path, frame=frame)
    for fc in obj.animation_data.action.fcurves:
        for k in fc.keyframe_points:
            k.interpolation = "LINEAR"


def camera(location, rotation, lens: float = 35.0) -> None:
    bpy.ops.object.camera_add(location=location, rotation=rotation)
    cam = bpy.context.object
    cam.data.lens = lens
    bpy.context.scene.camera = cam


def light(kind: str, location, rotation=(0.0, 0.0, 0.0), **data) -> bpy.types.Object:
    bpy.ops.object.light_add(type=kind, location=location, rotation=rotation)
    obj = bpy.context.object
    for key, value in data.items():
        setattr(obj.data, key, value)
    return obj


def sun_and_sky(frames: int, energy: float, angle: float, turn, sky, strength: float) -> None:
    """A sun turning from ``turn[0]`` to ``turn[1]`` (Euler angles) over the frames, and a sky of
    colour ``sky`` and ``strength`` as the world."""
    sun = light("SUN", (0, 0, 5), energy=energy, angle=angle)
    keyframes(sun, "rotation_euler", turn, frames)
    bg = bpy.context.scene.world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (*sky, 1.0)
    bg.inputs["Strength"].default_value = strength


# Each scene: objects as (object, W material, painting colour, pattern), then lights and world
# for W only. The paintings' T0 is the shadow painting: darker and bluer.


def stilllife(frames: int, lit: bool):
    objs = [
        (add("plane", size=8, location=(0, 0, 0)), diffuse("table", 0.55), (0.7, 0.5, 0.3), "checker"),
        (
            add("plane", size=8, location=(0, 2.5, 2), rotation=(math.pi / 2, 0, 0)),
            diffuse("wall", 0.7),
            (0.8, 0.75, 0.6),
            "blotch",
        ),
        (
            add("cylinder", radius=0.45, depth=1.6, location=(-1.3, 0.6, 0.8), vertices=48),
            diffuse("vase", 0.8),
            (0.3, 0.4, 0.8),
            "stripes",
        ),
        (
            add("torus", location=(0.2, -0.6, 0.25), major_radius=0.55, minor_radius=0.22),
            diffuse("torus", 0.8),
            (0.8, 0.3, 0.2),
            "",
        ),
        (
            add("cube", size=0.8, location=(1.4, 0.5, 0.4), rotation=(0, 0, 0.6)),
            diffuse("cube", 0.8),
            (0.3, 0.7, 0.4),
            "stripes",
        ),
        (
            add("uv_sphere", radius=0.45, location=(0.5, 0.9, 0.45), segments=48, ring_count=24),
            glossy("ball", 0.15),
            (0.9, 0.8, 0.2),
            "",
        ),
    ]
    camera((0.0, -5.5, 2.6), (1.2, 0.0, 0.0), 40.0)
    if lit:
        light("AREA", (-2.5, -2.5, 4.0), (0.6, -0.5, 0.0), energy=250.0, size=1.0)
        moving = light("POINT", (-2.5, -1.2, 1.4), energy=80.0, shadow_soft_size=0.05)
        keyframes(moving, "location", ((-2.5, -1.2, 1.4), (2.5, -1.2, 1.4)), frames)
    return objs


def room(frames: int, lit: bool):
    objs = [
        (add("plane", size=6, location=(0, 0, 0)), diffuse("floor", 0.5), (0.6, 0.45, 0.3), "checker"),
        (add("plane", size=6, location=(0, 0, 3)), diffuse("ceiling", 0.8), (0.9, 0.9, 0.85), ""),
        (
            add("plane", size=6, location=(0, 3, 1.5), rotation=(math.pi / 2, 0, 0)),
            diffuse("back", 0.7),
            (0.7, 0.6, 0.5),
            "blotch",
        ),
        (
            add("plane", size=6, location=(3, 0, 1.5), rotation=(0, math.pi / 2, 0)),
            diffuse("right", 0.7),
            (0.5, 0.6, 0.7),
            "stripes",
        ),
        (
            add("cube", size=1.0, location=(0.8, 1.2, 0.5), scale=(1.4, 0.7, 0.5)),
            diffuse("table", 0.8),
            (0.8, 0.3, 0.2),
            "",
        ),
        (
            add("uv_sphere", radius=0.4, location=(-0.6, 0.3, 0.4), segments=48, ring_count=24),
            glossy("ball", 0.2),
            (0.9, 0.8, 0.2),
            "",
        ),
        (
            add("cylinder", radius=0.25, depth=1.6, location=(1.9, -0.2, 0.8), vertices=32),
            diffuse("column", 0.8),
            (0.3, 0.7, 0.4),
            "stripes",
        ),
    ]
    # The left wall with a window: four boxes round an opening (1.2 m wide, 1 m high).
    for name, loc, scale in (
        ("below", (-3, 0, 0.5), (0.1, 3, 0.5)),
        ("above", (-3, 0, 2.5), (0.1, 3, 0.5)),
        ("front", (-3, -1.8, 1.5), (0.1, 1.2, 0.5)),
        ("behind", (-3, 1.8, 1.5), (0.1, 1.2, 0.5)),
    ):
        objs.append((add("cube", size=2.0, location=loc, scale=scale), diffuse(name, 0.7), (0.7, 0.65, 0.5), "blotch"))
    camera((0.6, -2.9, 1.5), (1.45, 0.0, 0.3), 18.0)
    if lit:
        sun = light("SUN", (-6, 0, 4), energy=12.0, angle=0.02)
        keyframes(sun, "rotation_euler", ((0.0, -1.0, 0.35), (0.0, -1.15, -0.35)), frames)
        light("POINT", (2.2, 2.2, 1.8), energy=15.0, shadow_soft_size=0.05)
        bpy.context.scene.cycles.sample_clamp_indirect = 0.0
    return objs


def yard(frames: int, lit: bool):
    objs = [(add("plane", size=20, location=(0, 4, 0)), bumpy("ground", 0.5, 40.0), (0.4, 0.6, 0.3), "blotch")]
    for i in range(11):
        slat = add("cube", size=1.0, location=(-2.5 + 0.5 * i, 1.5, 0.6), scale=(0.07, 0.05, 0.6))
        objs.append((slat, diffuse(f"slat{i}", 0.75), (0.7, 0.5, 0.3), "stripes"))
    objs.append(
        (
            add("cube", size=1.0, location=(0, 1.5, 1.1), scale=(2.8, 0.04, 0.05)),
            diffuse("rail", 0.75),
            (0.7, 0.5, 0.3),
            "",
        )
    )
    ball = add("uv_sphere", radius=0.35, location=(-1.5, -0.3, 0.35), segments=48, ring_count=24)
    objs.append((ball, diffuse("ball", 0.8), (0.8, 0.2, 0.2), "stripes"))
    keyframes(ball, "location", ((-1.5, -0.3, 0.35), (1.0, -0.3, 0.35)), frames)
    keyframes(ball, "rotation_euler", ((0.0, 0.0, 0.0), (0.0, 2.5 / 0.35, 0.0)), frames)
    camera((0.0, -3.4, 1.2), (1.4, 0.0, 0.0), 35.0)
    if lit:
        sun_and_sky(frames, 3.0, 0.03, ((0.9, 0.0, -0.6), (0.9, 0.0, 0.2)), (0.3, 0.45, 0.8), 0.6)
    return objs


def studio(frames: int, lit: bool):
    floor = add("plane", size=10, location=(0, 0, 0))
    back = add("plane", size=10, location=(0, 3, 3), rotation=(math.pi / 2, 0, 0))
    objs = [
        (floor, glossy("floor", 0.35), (0.5, 0.5, 0.6), "checker"),
        (back, diffuse("back", 0.6), (0.6, 0.6, 0.7), "blotch"),
    ]
    bpy.ops.mesh.primitive_monkey_add(size=1.4, location=(-0.5, 0.3, 0.75), rotation=(0.3, 0, 0.4))
    head = bpy.context.object
    mod = head.modifiers.new("subsurf", "SUBSURF")
    mod.levels = mod.render_levels = 2
    bpy.ops.object.shade_smooth()
    objs.append((head, diffuse("head", 0.8), (0.8, 0.55, 0.4), ""))
    objs.append(
        (
            add("cone", radius1=0.5, depth=1.2, location=(1.3, 0.2, 0.6), vertices=48),
            diffuse("cone", 0.8),
            (0.3, 0.5, 0.8),
            "stripes",
        )
    )
    gem = add("uv_sphere", radius=0.08, location=(0.5, -0.6, 0.4))
    objs.append((gem, emitter("gem", 40.0), (1.0, 1.0, 0.8), ""))
    camera((0.0, -4.8, 1.9), (1.3, 0.0, 0.0), 40.0)
    if lit:
        spot = light("SPOT", (0, -3, 4), energy=600.0, spot_size=0.7, spot_blend=0.2, shadow_soft_size=0.2)
        keyframes(spot, "rotation_euler", ((0.7, 0.0, 0.5), (0.7, 0.0, -0.5)), frames)
        light("AREA", (3, -2, 3), (0.8, 0.6, 0.0), energy=60.0, size=2.0)
    return objs


def wall(frames: int, lit: bool):
    objs = [
        (
            add("plane", size=6, location=(0, 1.0, 1.5), rotation=(math.pi / 2, 0, 0)),
            bumpy("wall", 0.7, 25.0),
            (0.75, 0.55, 0.4),
            "blotch",
        ),
        (add("plane", size=6, location=(0, -1.0, 0)), bumpy("floor", 0.5, 60.0), (0.5, 0.45, 0.35), "checker"),
        (
            add("cube", size=1.0, location=(-0.9, 0.6, 0.9), scale=(0.8, 0.3, 0.06)),
            diffuse("shelf", 0.8),
            (0.3, 0.5, 0.7),
            "",
        ),
        (
            add("uv_sphere", radius=0.3, location=(0.8, 0.3, 0.3), segments=48, ring_count=24),
            diffuse("ball", 0.8),
            (0.8, 0.3, 0.2),
            "stripes",
        ),
    ]
    camera((0.0, -3.2, 1.3), (1.45, 0.0, 0.0), 35.0)
    if lit:
        # A small light grazing the wall: its bumps cast their own shadows, and the light moves.
        moving = light("POINT", (-2.0, 0.1, 2.4), energy=60.0, shadow_soft_size=0.05)
        keyframes(moving, "location", ((-2.0, 0.1, 2.4), (2.0, 0.1, 2.4)), frames)
        light("AREA", (0.0, -3.0, 3.0), (0.9, 0.0, 0.0), energy=40.0, size=3.0)
    return objs


def quarry(frames: int, lit: bool):
    """A bright exterior of stone: a brick wall and a cobbled ground (bump from brick and
    Voronoi textures), stone blocks, a turning sun and a bright sky."""
    objs = [
        (
            add("plane", size=8, location=(0.5, 2.0, 2.0), rotation=(math.pi / 2, 0, 0.35)),
            bricks("bricks", 0.6),
            (0.75, 0.45, 0.35),
            "checker",
        ),
        (add("plane", size=16, location=(0, 2, 0)), stones("cobbles", 0.45, 14.0), (0.55, 0.5, 0.4), "blotch"),
    ]
    for i, (x, y, size) in enumerate(((-1.6, 0.6, 0.7), (-0.5, 1.2, 0.5), (1.2, 0.3, 0.8))):
        block = add("cube", size=size, location=(x, y, size / 2), rotation=(0, 0, 0.4 * i))
        objs.append((block, stones(f"block{i}", 0.6, 6.0), (0.4, 0.55, 0.7), "stripes"))
    camera((0.0, -3.6, 1.4), (1.38, 0.0, 0.0), 32.0)
    if lit:
        sun_and_sky(frames, 2.5, 0.02, ((0.7, 0.3, -0.9), (0.8, 0.0, 0.5)), (0.45, 0.55, 0.8), 0.5)
    return objs


def cellar(frames: int, lit: bool):
    """A dim interior lit by a small moving lamp: a glass ball (caustics: fireflies), a
    polished metal plate, diffuse walls; nothing clamped."""
    objs = [
        (add("plane", size=6, location=(0, 0, 0)), diffuse("floor", 0.4), (0.5, 0.4, 0.3), "checker"),
        (
            add("plane", size=6, location=(0, 2.0, 1.5), rotation=(math.pi / 2, 0, 0)),
            diffuse("back", 0.6),
            (0.6, 0.55, 0.5),
            "stripes",
        ),
        (
            add("plane", size=6, location=(-2.2, 0, 1.5), rotation=(0, math.pi / 2, 0)),
            diffuse("side", 0.6),
            (0.5, 0.6, 0.55),
            "blotch",
        ),
        (
            add("uv_sphere", radius=0.4, location=(-0.5, 0.3, 0.4), segments=48, ring_count=24),
            glass("glass"),
            (0.9, 0.8, 0.3),
            "",
        ),
        (
            add("cube", size=1.0, location=(0.9, 0.8, 0.02), scale=(0.9, 0.6, 0.02)),
            glossy("plate", 0.05),
            (0.3, 0.4, 0.8),
            "",
        ),
        (
            add("cylinder", radius=0.2, depth=1.0, location=(0.6, 0.9, 0.5), vertices=32),
            diffuse("jar", 0.8),
            (0.8, 0.3, 0.2),
            "stripes",
        ),
    ]
    camera((0.0, -3.0, 1.3), (1.35, 0.0, 0.0), 30.0)
    if lit:
        lamp = light("POINT", (-1.2, -0.4, 1.6), energy=50.0, shadow_soft_size=0.03)
        keyframes(lamp, "location", ((-1.2, -0.4, 1.6), (1.4, -0.2, 1.4)), frames)
        bpy.context.scene.cycles.sample_clamp_indirect = 0.0
    return objs


def build(name: str, pass_name: str, frames: int) -> None:
    lit = pass_name.startswith("W")
    if name.endswith("-slow"):
        name, TRAVEL[0] = name[: -len("-slow")], SLOW
    objs = globals()[name](frames, lit)
    for obj, w_mat, colour, pattern in objs:
        if lit:
            mat = w_mat
        else:
            c = colour if pass_name == "T1" else (0.35 * colour[0], 0.4 * colour[1], 0.3 + 0.5 * colour[2])
            mat = painting(f"{obj.name}_{pass_name}", c, pattern)
        obj.data.materials.append(mat)


def main() -> None:
    a = args()
    scene = reset(a.size, a.frames)
    scene.cycles.samples = a.spp
    scene.cycles.seed = 7
    scene.cycles.use_animated_seed = a.seed == "animated"
    build(a.scene, a.pass_name, a.frames)
    s = scene.render.image_settings
    s.color_depth, s.exr_codec, s.color_mode = "16", "ZIP", "RGB"
    if a.pass_name.startswith("W") and a.spp < 1024:
        s.file_format = "OPEN_EXR_MULTILAYER"
        scene.view_layers[0].cycles.denoising_store_passes = True
    else:
        s.file_format = "OPEN_EXR"
    folder = os.path.join(a.out, a.scene, a.pass_name)
    tmp = folder + ".tmp"
    os.makedirs(tmp, exist_ok=True)
    scene.render.filepath = os.path.join(tmp, f"{a.pass_name}.####")
    bpy.ops.render.render(animation=True)
    os.replace(tmp, folder)


main()
