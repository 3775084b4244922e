"""Runs inside Blender: renders a proxy's glTF as an ID image, each object emitting its own
colour (object k of the glTF's order: red = (k + 1) / 16), Cycles, 1 sample at the pixel centre.

    blender -b --factory-startup --python-exit-code 3 --python blender_id_render.py -- IN.glb SCRIPT_DIR OUT.exr
"""

import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1 :]
source, script_dir, target = args[:3]
sys.path.insert(0, script_dir)
from blender_script import import_proxy  # noqa: E402 - the shipped script, from its folder

import_proxy(source)
scene = bpy.context.scene
order = list(scene.get("bary_proxy")["order"])
for obj in scene.objects:
    if obj.type != "MESH":
        continue
    material = bpy.data.materials.new(f"id_{obj.name}")
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    emission = nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = ((order.index(obj.name) + 1) / 16.0, 0.0, 0.0, 1.0)
    output = nodes.new("ShaderNodeOutputMaterial")
    material.node_tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
    obj.data.materials.clear()
    obj.data.materials.append(material)
world = bpy.data.worlds.new("black")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
scene.world = world
scene.render.engine = "CYCLES"
scene.cycles.samples = 1
scene.cycles.use_denoising = False
scene.cycles.use_preview_denoising = False
scene.cycles.filter_width = 0.01
scene.cycles.max_bounces = 0
scene.cycles.seed = 0
scene.view_settings.view_transform = "Standard"
scene.render.film_transparent = False
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.filepath = target
bpy.ops.render.render(write_still=True)
