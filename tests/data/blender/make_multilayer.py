"""Render the small Blender multilayer EXR that the renderer-layout tests read.

    blender --background --factory-startup --python tests/data/blender/make_multilayer.py

Debian's Blender 3.4 (``apt-get install blender``), Cycles on the CPU: a 64x48 frame of a cube on
a plane, lit by a key light in the light group ``key`` and a fill light outside it, written as
one multilayer EXR (half, ZIP) with the passes Combined, Combined_key (the light group), Depth,
Normal and Diffuse Colour: channels such as ``ViewLayer.Combined.R`` and
``ViewLayer.Combined_key.R``. CI reads the committed file and needs no Blender.
"""

import os

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "multilayer.exr")

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 8
scene.cycles.use_denoising = False
scene.cycles.seed = 1
scene.render.resolution_x, scene.render.resolution_y = 64, 48
scene.render.resolution_percentage = 100
scene.render.film_transparent = True  # an alpha that varies: the cube and plane over nothing

bpy.ops.mesh.primitive_plane_add(size=6, location=(0, 0, 0))
bpy.ops.mesh.primitive_cube_add(size=1.2, location=(0.3, 0.2, 0.6))
cube = bpy.context.active_object
material = bpy.data.materials.new("warm")
material.use_nodes = True
material.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.8, 0.35, 0.1, 1)
cube.data.materials.append(material)

bpy.ops.object.camera_add(location=(3.2, -3.2, 2.6), rotation=(1.1, 0, 0.785))
scene.camera = bpy.context.active_object

layer = scene.view_layers[0]
layer.lightgroups.add(name="key")
bpy.ops.object.light_add(type="POINT", location=(2, -1, 3))
key = bpy.context.active_object
key.data.energy = 600
key.lightgroup = "key"
bpy.ops.object.light_add(type="AREA", location=(-2, 1, 3))
bpy.context.active_object.data.energy = 150

layer.use_pass_z = True
layer.use_pass_normal = True
layer.use_pass_diffuse_color = True

settings = scene.render.image_settings
settings.file_format = "OPEN_EXR_MULTILAYER"
settings.color_depth = "16"
settings.exr_codec = "ZIP"
scene.render.filepath = OUT
bpy.ops.render.render(write_still=True)
