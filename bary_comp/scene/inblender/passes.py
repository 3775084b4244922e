"""Each pass's scene: T passes (the painting emitted, no light, a black world with the backdrop)
and W passes (a plain diffuse under the scene's lights and world, light groups for the parts).

A render of the scene ("a job") writes one or more passes: a T pass alone; in Cycles every W pass
of the same samples and frames at once, each light and the world a light group of their own, so
one render gives W and every W_<light> and W_world from the same samples, and the parts sum to W;
in EEVEE, which has no light groups, one render per W pass with the other lights hidden.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import bpy

from . import camera as cam
from . import compat, materials, ripple
from .errors import SceneError
from .protocol import Look, PassSpec, Request

# object types that draw surfaces and take materials
GEOMETRY_TYPES = ("MESH", "CURVE", "SURFACE", "META", "FONT", "CURVES", "POINTCLOUD")
WORLD_GROUP = "bary_world"


@dataclass
class Job:
    """One render per frame writing ``passes``: ``prepare`` sets the scene up (once, just before
    the job's first frame), ``per_frame`` again at each frame (the camera projection), and
    ``sources`` says what each pass is: the whole render (None) or the sum of light groups."""

    passes: list[PassSpec]
    prepare: Callable[[Any], None]  # given the view layer rendered
    sources: dict[str, list[str] | None] = field(default_factory=dict)
    per_frame: list[Callable[[int], None]] = field(default_factory=list)
    alpha: bool = False

    @property
    def samples(self) -> int | None:
        """The passes' own samples (a job's passes share them), or None: the request's."""
        return self.passes[0].samples

    @property
    def frames(self) -> tuple[int, ...] | None:
        return self.passes[0].frames


def scene_objects(scene: Any) -> list[Any]:
    """The scene's objects and those it draws through instances (collection instances, particle
    systems), whose materials and lights the passes must set up too."""
    found: dict[str, Any] = {}
    stack = list(scene.objects)
    while stack:
        obj = stack.pop()
        if obj.name_full in found:
            continue
        found[obj.name_full] = obj
        if obj.instance_type == "COLLECTION" and obj.instance_collection is not None:
            stack.extend(obj.instance_collection.all_objects)
        for system in getattr(obj, "particle_systems", ()):
            settings = system.settings
            if settings.instance_object is not None:
                stack.append(settings.instance_object)
            if settings.instance_collection is not None:
                stack.extend(settings.instance_collection.all_objects)
    return sorted(found.values(), key=lambda o: o.name_full)


def geometry_objects(scene: Any) -> list[Any]:
    return [o for o in scene_objects(scene) if o.type in GEOMETRY_TYPES]


def light_objects(scene: Any) -> list[Any]:
    return [o for o in scene_objects(scene) if o.type == "LIGHT"]


def check_objects(scene: Any, request: Request) -> None:
    names = {o.name for o in geometry_objects(scene)}
    unknown = sorted(set(request.objects) - names)
    if unknown:
        raise SceneError(f"not a geometry object of the scene; its objects are {sorted(names)}", object=unknown[0])
    lights = {o.name for o in light_objects(scene)}
    for spec in request.passes:
        missing = sorted(set(spec.lights or ()) - lights)
        if missing:
            raise SceneError(
                f"pass {spec.name}: no such light in the scene; its lights are {sorted(lights)}", object=missing[0]
            )


def _editable(obj: Any) -> Any:
    if obj.library is not None or obj.override_library is not None:
        obj = obj.make_local()
    if obj.data is not None and obj.data.library is not None:
        obj.data = obj.data.make_local()
    return obj


def assign(obj: Any, material: Any) -> None:
    """``material`` on every slot of ``obj``, linked to the object (so a mesh shared by several
    objects takes each object's own)."""
    obj = _editable(obj)
    if len(obj.material_slots) == 0:
        if obj.data.users > 1:
            obj.data = obj.data.copy()
        obj.data.materials.append(None)
    for slot in obj.material_slots:
        slot.link = "OBJECT"
        slot.material = material


# --- sticky projection ---------------------------------------------------------------------


def write_rest_positions(scene: Any, request: Request, size: tuple[int, int]) -> cam.ViewParams:
    """Store each mesh's vertices' positions in the projection camera's space at the projection
    frame as the attribute ``bary_rest_proj``; the view of that camera at that frame."""
    projection = request.projection
    frame = projection.frame if projection.frame is not None else (request.frames or (scene.frame_start,))[0]
    scene.frame_set(frame)
    camera = cam.find_camera(scene, projection.camera or request.camera, "projection camera")
    params = cam.view_params(camera, scene, size)
    world_to_camera = camera.matrix_world.normalized().inverted()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    for obj in geometry_objects(scene):
        if obj.type != "MESH":
            raise SceneError(
                f"sticky projection stores rest positions on meshes; this is a {obj.type.lower()} (convert it to a mesh)",
                object=obj.name,
                frame=frame,
            )
        obj = _editable(obj)
        if obj.data.users > 1:
            obj.data = obj.data.copy()
        mesh = obj.data
        evaluated = obj.evaluated_get(depsgraph)
        shaped = evaluated.to_mesh()
        try:
            # the deformed positions at the projection frame when the modifiers keep the vertices;
            # else (subdivision, remeshing) the mesh's own vertices, moved as the object is
            source = shaped if len(shaped.vertices) == len(mesh.vertices) else mesh
            matrix = world_to_camera @ evaluated.matrix_world
            positions = [tuple(matrix @ v.co) for v in source.vertices]
        finally:
            evaluated.to_mesh_clear()
        attribute = mesh.attributes.get(materials.REST_ATTRIBUTE) or mesh.attributes.new(
            materials.REST_ATTRIBUTE, "FLOAT_VECTOR", "POINT"
        )
        attribute.data.foreach_set("vector", [c for p in positions for c in p])
    return params


# --- T passes ------------------------------------------------------------------------------


def painting_job(scene: Any, request: Request, spec: PassSpec, image: Any, size: tuple[int, int], sticky: Any) -> Job:
    """One T pass: each object emits ``image`` projected, no light renders, the world is black
    but for the backdrop. ``sticky``: the projection camera's view at the projection frame
    (the rest positions written), or None to follow the render camera."""
    assert spec.painting is not None
    projections: list[materials.ProjectionNodes] = []
    backdrop: list[materials.Backdrop] = []

    def prepare(layer: Any) -> None:
        for obj in geometry_objects(scene):
            look = request.objects.get(obj.name, Look())
            material, nodes = materials.painting_material(
                f"bary_{spec.name}_{obj.name}", image, look, sticky is not None
            )
            assign(obj, material)
            ripple.add_ripple(material, obj, scene.camera, size)
            projections.append(nodes)
            if sticky is not None:
                nodes.set(sticky)
        for light in light_objects(scene):
            light.hide_render = True
        backdrop.append(materials.backdrop_world(image if request.backdrop == "painting" else None))
        scene.world = backdrop[0].world
        scene.render.film_transparent = request.backdrop == "transparent"

    def follow_camera(frame: int) -> None:
        """The projection (camera mode) and the backdrop (always) follow the render camera."""
        camera = scene.camera
        if camera is None:
            raise SceneError("the scene has no camera at this frame (its camera markers leave none)", frame=frame)
        params = cam.view_params(camera, scene, size)
        backdrop[0].set(params, camera)
        if sticky is None:
            scale = cam.uniform_scale(camera)
            for nodes in projections:
                nodes.set(params, camera, scale)

    alpha = request.backdrop == "transparent"
    return Job([spec], prepare, {spec.name: None}, [follow_camera], alpha)


# --- W passes ------------------------------------------------------------------------------


def _weight_scene(scene: Any, request: Request, world: Any, hide: dict[str, bool], size: tuple[int, int]) -> None:
    for obj in geometry_objects(scene):
        material = materials.weight_material(f"bary_W_{obj.name}", request.objects.get(obj.name, Look()))
        assign(obj, material)
        ripple.add_ripple(material, obj, scene.camera, size)
    for light in light_objects(scene):
        light.hide_render = hide[light.name]
    scene.world = world
    scene.render.film_transparent = False


def weight_jobs(scene: Any, request: Request, specs: list[PassSpec], size: tuple[int, int]) -> list[Job]:
    """Cycles: one job for every W pass, each light and the world a light group; EEVEE (no light
    groups): a job per pass, with the lights it leaves out hidden and, without the world, a black one."""
    lights = light_objects(scene)
    hidden = {light.name: light.hide_render for light in lights}
    world = scene.world
    if request.render.engine == "cycles" and compat.has_light_groups():
        groups = {light.name: f"bary_L{index}" for index, light in enumerate(lights)}

        def prepare(layer: Any) -> None:
            _weight_scene(scene, request, world, hidden, size)
            existing = {group.name for group in layer.lightgroups}
            for light in lights:
                if groups[light.name] not in existing:
                    compat.add_light_group(layer, groups[light.name])
                _editable(light).lightgroup = groups[light.name]
            if WORLD_GROUP not in existing:
                compat.add_light_group(layer, WORLD_GROUP)  # empty without a world: W_world is black
            if world is not None:
                world.lightgroup = WORLD_GROUP

        # one render per set of samples and frames, every W pass of the set from its samples
        sets: dict[tuple[Any, Any], list[PassSpec]] = {}
        for spec in specs:
            sets.setdefault((spec.samples, spec.frames), []).append(spec)
        return [
            Job(group, prepare, {s.name: _group_names(s, lights, groups) for s in group}) for group in sets.values()
        ]
    jobs = []
    for spec in specs:
        wanted = {light.name for light in lights} if spec.lights is None else set(spec.lights)
        hide = {light.name: hidden[light.name] or light.name not in wanted for light in lights}

        def prepare_one(layer: Any, hide: dict[str, bool] = hide, with_world: bool = spec.world) -> None:
            _weight_scene(scene, request, world if with_world else compat.black_world("bary_black"), hide, size)

        jobs.append(Job([spec], prepare_one, {spec.name: None}))
    return jobs


def _group_names(spec: PassSpec, lights: list[Any], groups: dict[str, str]) -> list[str] | None:
    """The light groups a W pass sums; None: the whole render (every light and the world)."""
    if spec.lights is None and spec.world:
        return None
    names = [light.name for light in lights] if spec.lights is None else list(spec.lights)
    return [groups[name] for name in names] + ([WORLD_GROUP] if spec.world else [])
