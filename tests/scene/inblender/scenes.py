"""Test scenes built inside Blender from plain descriptions (cases.py writes them), saved as .blend.

Run by batch.py in Blender's Python; imports bpy, so pytest never imports it. A description holds
cameras (location, XYZ Euler rotation, lens, sensor, shift, orthographic scale), objects (planes,
boxes, UV spheres from vertex lists, with keyframed locations, a stretching shape key and
``bary_*`` properties), lights and an optional world colour.
"""

import math

import bpy
from mathutils import Vector


def _mesh(name, vertices, faces, smooth=False):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in vertices], [], [tuple(f) for f in faces])
    mesh.update()
    for polygon in mesh.polygons:
        polygon.use_smooth = smooth
    return mesh


def _grid(size, cuts):
    """A plane in z=0 of ``size`` (x, y), ``cuts`` quads a side, facing +z."""
    sx, sy = size
    n = cuts + 1
    vertices = [((i / cuts - 0.5) * sx, (j / cuts - 0.5) * sy, 0.0) for j in range(n) for i in range(n)]
    faces = [(j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i) for j in range(cuts) for i in range(cuts)]
    return vertices, faces


def _box(low, high):
    (x0, y0, z0), (x1, y1, z1) = low, high
    vertices = [(x, y, z) for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return vertices, faces


def _sphere(name, radius, segments, rings):
    """A UV sphere (its poles on z) from vertex lists, so two builds are the same mesh."""
    vertices = [(0.0, 0.0, radius)]
    for ring in range(1, rings):
        theta = math.pi * ring / rings
        for segment in range(segments):
            phi = 2 * math.pi * segment / segments
            vertices.append(
                (
                    radius * math.sin(theta) * math.cos(phi),
                    radius * math.sin(theta) * math.sin(phi),
                    radius * math.cos(theta),
                )
            )
    vertices.append((0.0, 0.0, -radius))
    south = len(vertices) - 1

    def at(ring, segment):  # ring 1 .. rings - 1
        return 1 + (ring - 1) * segments + segment % segments

    faces = [(0, at(1, s), at(1, s + 1)) for s in range(segments)]
    faces += [
        (at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s + 1)) for r in range(1, rings - 1) for s in range(segments)
    ]
    faces += [(at(rings - 1, s), south, at(rings - 1, s + 1)) for s in range(segments)]
    return _mesh(name, vertices, faces, smooth=True)


def _object(scene, spec):
    kind = spec["kind"]
    if kind == "plane":
        mesh = _mesh(spec["name"], *_grid(spec["size"], spec.get("cuts", 1)))
    elif kind == "box":
        mesh = _mesh(spec["name"], *_box(spec["min"], spec["max"]))
    elif kind == "sphere":
        mesh = _sphere(spec["name"], spec["radius"], spec.get("segments", 96), spec.get("rings", 48))
    else:
        raise ValueError(kind)
    obj = bpy.data.objects.new(spec["name"], mesh)
    _collection(scene, spec.get("collection")).objects.link(obj)
    if "emission" in spec:  # a material of its own, which the passes must replace
        material = bpy.data.materials.new(spec["name"] + " material")
        material.use_nodes = True
        tree = material.node_tree
        emission = tree.nodes.new("ShaderNodeEmission")
        emission.inputs["Color"].default_value = (*spec["emission"], 1.0)
        output = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial")
        tree.links.new(emission.outputs[0], output.inputs["Surface"])
        mesh.materials.append(material)
    obj.location = spec.get("location", (0, 0, 0))
    obj.rotation_euler = spec.get("rotation", (0, 0, 0))
    for key, value in spec.get("properties", {}).items():
        obj[key] = value
    for key in spec.get("keys", []):
        obj.location = key["location"]
        obj.keyframe_insert("location", frame=key["frame"])
    stretch = spec.get("stretch")
    if stretch:
        obj.shape_key_add(name="Basis")
        shape = obj.shape_key_add(name="stretch")
        for point in shape.data:
            point.co = Vector([c * s for c, s in zip(point.co, stretch["scale"])])
        for frame, value in stretch["values"]:
            shape.value = value
            shape.keyframe_insert("value", frame=frame)
    return obj


def _collection(scene, name):
    """The scene's own collection, or a collection of that name outside the scene (instanced)."""
    if name is None:
        return scene.collection
    return bpy.data.collections.get(name) or bpy.data.collections.new(name)


def _instance(scene, spec):
    empty = bpy.data.objects.new(spec["name"], None)
    empty.instance_type = "COLLECTION"
    empty.instance_collection = _collection(scene, spec["collection"])
    empty.location = spec.get("location", (0, 0, 0))
    scene.collection.objects.link(empty)


def _camera(scene, spec):
    data = bpy.data.cameras.new(spec["name"])
    data.lens = spec.get("lens", 50.0)
    data.sensor_width = spec.get("sensor", 36.0)
    data.sensor_fit = "AUTO"
    data.shift_x, data.shift_y = spec.get("shift", (0.0, 0.0))
    data.clip_end = 1000.0
    if spec.get("ortho_scale"):
        data.type = "ORTHO"
        data.ortho_scale = spec["ortho_scale"]
    obj = bpy.data.objects.new(spec["name"], data)
    scene.collection.objects.link(obj)
    obj.location = spec["location"]
    obj.rotation_euler = spec["rotation"]
    if spec.get("active", True):
        scene.camera = obj


def _light(scene, spec):
    data = bpy.data.lights.new(spec["name"], spec["type"])
    data.energy = spec["strength"]
    data.color = spec.get("colour", (1.0, 1.0, 1.0))
    if spec["type"] == "SUN":
        data.angle = spec.get("angle", 0.0)
    else:
        data.shadow_soft_size = spec.get("radius", 0.0)
    obj = bpy.data.objects.new(spec["name"], data)
    _collection(scene, spec.get("collection")).objects.link(obj)
    if "towards" in spec:  # a sun shines down its -Z: its +Z points at the light
        obj.rotation_euler = Vector(spec["towards"]).to_track_quat("Z", "Y").to_euler()
    obj.location = spec.get("location", (0, 0, 10))


def build(spec, path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = spec["resolution"]
    scene.render.resolution_percentage = 100
    scene.frame_start, scene.frame_end = spec.get("frames", (1, 1))
    for camera in spec.get("cameras", []):
        _camera(scene, camera)
    for obj in spec.get("objects", []):
        _object(scene, obj)
    for light in spec.get("lights", []):
        _light(scene, light)
    for instance in spec.get("instances", []):
        _instance(scene, instance)
    world = spec.get("world")
    if world is not None:
        data = bpy.data.worlds.new("World")
        data.use_nodes = True
        background = data.node_tree.nodes["Background"]
        background.inputs["Color"].default_value = (*world["colour"], 1.0)
        background.inputs["Strength"].default_value = world.get("strength", 1.0)
        scene.world = data
    else:
        scene.world = None
    scene.frame_set(scene.frame_start)
    bpy.ops.wm.save_as_mainfile(filepath=path)
    stem = path[: -len(".blend")]
    for kind in spec.get("export", []):
        _export(kind, f"{stem}.{kind}")


def _export(kind, path):
    if kind == "glb":
        import numpy

        if not hasattr(numpy, "bool"):  # 3.4's glTF add-on calls numpy.bool
            numpy.bool = bool
        bpy.ops.export_scene.gltf(filepath=path, export_format="GLB", export_extras=True, export_cameras=True)
    elif kind == "obj":
        bpy.ops.wm.obj_export(filepath=path)
    elif kind == "fbx":
        bpy.ops.export_scene.fbx(filepath=path)
    else:
        raise ValueError(kind)
