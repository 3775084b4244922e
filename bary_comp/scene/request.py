"""The requests the scene script gets (docs/scene-protocol.md), built from the options and the
scene's description, and every check that can be made before Blender renders.

Per-object settings are resolved here, each key from the first of: ``--object``, the recipe's
``[objects.NAME]``, the object's ``bary_*`` custom properties, the defaults
(:data:`OBJECT_DEFAULTS`). Light names become pass names by :func:`light_pass_names`.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from bary_comp.colour.config import LINEAR_REC709, SRGB, load_config
from bary_comp.colour.spaces import detect_input_space
from bary_comp.errors import BaryCompError, InputError, UsageError
from bary_comp.io.probe import read_props
from bary_comp.objects import SCENE_KEYS, ObjectSettings, check_names, settings_from_properties
from bary_comp.recipe.scene_model import SceneOptions
from bary_comp.scene.describe import Description
from bary_comp.scene.inblender.protocol import WORLD, light_pass_names
from bary_comp.settings import LightRig, PaintingSpace, Projection, SceneLights

PROTOCOL = 1
#: An object's settings where nothing sets them: a plain painted surface, W's albedo white.
OBJECT_DEFAULTS = ObjectSettings(reflection=0.0, transmission=0.0, ior=1.45, fresnel=False, colour=(1.0, 1.0, 1.0))
#: The colour-space names of the protocol, which the script maps to its Blender's own.
PROTOCOL_SPACES = {PaintingSpace.srgb: "sRGB", PaintingSpace.linear: "Linear", PaintingSpace.raw: "Non-Color"}
#: What T0 and T1 show where no proxy covers a pixel: their painting, as a backdrop.
BACKDROP = "painting"
#: Pixels the aspect of a painting may be off the camera's (its height scaled to the render's width).
ASPECT_TOLERANCE_PX = 1.0


@dataclass(frozen=True)
class Painting:
    """A painting as the script gets it, and what the cache keys on: its bytes' digest."""

    label: str  # "T0", "T1", "T1_<light>"
    path: str
    space: PaintingSpace
    digest: str
    width: int
    height: int

    def entry(self) -> dict[str, str]:
        return {"path": self.path, "colourspace": PROTOCOL_SPACES[self.space]}


def _space_of(props, option: str) -> PaintingSpace:
    cfg = load_config()
    name = detect_input_space(props, cfg, None, option).name
    if cfg.is_data(name):
        return PaintingSpace.raw
    if cfg.equivalent(name, SRGB):
        return PaintingSpace.srgb
    if cfg.equivalent(name, LINEAR_REC709):
        return PaintingSpace.linear
    raise InputError(
        f"the painting is in {name}, which Blender takes only as sRGB, linear Rec.709 or raw values: "
        f"convert it, or give {option} srgb|linear|raw",
        path=props.path,
    )


def _digest(path: str) -> str:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError as exc:
        raise InputError(f"cannot read the painting ({exc.strerror or exc})", path=path) from None
    return h.hexdigest()


def read_painting(label: str, path: str, space: PaintingSpace | None, option: str) -> Painting:
    """A painting checked before Blender starts: a still image that OpenImageIO reads, in a colour
    space Blender decodes (``space``, else the file's metadata, else the convention of its format)."""
    path = os.path.abspath(path)
    if os.path.isdir(path):
        raise InputError(f"{label} painting: a folder; the scene stage takes one still image", path=path)
    if not os.path.isfile(path):
        raise InputError(f"{label} painting: no such file", path=path)
    try:
        props = read_props(path)
    except BaryCompError as exc:
        raise InputError(f"{label} painting: {exc.message}", path=path) from None
    chosen = space if space is not None else _space_of(props, f"--{label.lower()}-painting-colorspace")
    return Painting(label, path, PaintingSpace(chosen), _digest(path), props.width, props.height)


@dataclass(frozen=True)
class PassSpec:
    """One pass: ``T0``, ``T1``, ``T1_<light>`` (a painting) or ``W``, ``W_<light>``, ``W_world``
    (weights of every light, of one, of the world alone)."""

    name: str
    kind: str  # "painting" or "weight" (the protocol's)
    painting: str | None = None  # the label in the request's paintings
    lights: tuple[str, ...] | None = None  # Blender's names; None: every light
    world: bool = True
    light: str | None = None  # the light's pass name part, for a light's own pass

    @property
    def group(self) -> str:
        """Whose samples it takes: ``T0``, ``T1`` or ``W``."""
        return "W" if self.kind == "weight" else ("T0" if self.name == "T0" else "T1")

    def entry(self) -> dict[str, Any]:
        if self.kind == "painting":
            return {"name": self.name, "kind": "painting", "painting": self.painting}
        lights = None if self.lights is None else list(self.lights)
        return {"name": self.name, "kind": "weight", "lights": lights, "world": self.world}


@dataclass(frozen=True)
class SceneJob:
    """Everything a render of the scene's passes is made from, checked."""

    options: SceneOptions
    description: Description
    camera: str
    resolution: tuple[int, int]
    frames: tuple[int, ...]
    paintings: Mapping[str, Painting]
    objects: Mapping[str, ObjectSettings]  # every object, every scene key set
    passes: tuple[PassSpec, ...]
    light_names: Mapping[str, str]  # pass name part -> Blender's name
    light_rig: LightRig = LightRig.none  # resolved: the scene's lights decide the default

    def rig_entry(self) -> dict[str, Any] | None:
        """The request's ``light_rig``: the rig and the frames its arc spans (the job's first to last)."""
        if self.light_rig == LightRig.none:
            return None
        return {"kind": str(self.light_rig), "first_frame": min(self.frames), "last_frame": max(self.frames)}


def resolve_objects(
    description: Description,
    recipe_objects: Mapping[str, ObjectSettings],
    cli_objects: Mapping[str, ObjectSettings],
    *,
    scene: str,
    recipe: str | None,
) -> dict[str, ObjectSettings]:
    """Each object's settings: ``--object`` over the recipe over its custom properties over the defaults."""
    names = description.object_names
    check_names(recipe_objects, names, f"{recipe}: [objects]" if recipe else "[objects]")
    check_names(cli_objects, names, "--object")
    out: dict[str, ObjectSettings] = {}
    for o in description.objects:
        found = settings_from_properties(o.properties, f"{scene}: object {o.name!r}'s custom properties")
        merged = OBJECT_DEFAULTS.merged(found).merged(recipe_objects.get(o.name, ObjectSettings()))
        merged = merged.merged(cli_objects.get(o.name, ObjectSettings()))
        out[o.name] = ObjectSettings(**{k: getattr(merged, k) for k in SCENE_KEYS})
    return out


def _camera(options: SceneOptions, description: Description) -> str:
    cameras = ", ".join(repr(c) for c in description.cameras) or "none"
    if options.camera is not None:
        if options.camera not in description.cameras:
            raise InputError(
                f"--camera: no camera named {options.camera!r}; the cameras are {cameras}", path=options.scene
            )
        return options.camera
    if description.camera is None:
        raise InputError(
            "the scene has no camera: add one (and make it the scene's camera) or name one with --camera"
            + (f" (the cameras: {cameras})" if description.cameras else ""),
            path=options.scene,
        )
    return description.camera


def check_aspect(painting: Painting, resolution: tuple[int, int]) -> None:
    """A painting must have the camera's aspect (within a pixel at the render's size)."""
    width, height = resolution
    scaled = painting.height * width / painting.width
    if abs(scaled - height) > ASPECT_TOLERANCE_PX:
        raise InputError(
            f"{painting.label} painting: {painting.width}x{painting.height} is not the camera's aspect "
            f"({width}x{height}, {width / height:.4g}:1 against {painting.width / painting.height:.4g}:1); "
            "crop or pad the painting, or give --resolution",
            path=painting.path,
        )


def _light_paintings(
    options: SceneOptions, given: Mapping[str, Painting], parts: Mapping[str, str]
) -> dict[str, Painting]:
    """The lights' own paintings by pass name part; a light is named by its Blender name or its part."""
    by_name = {name: part for name, part in parts.items()} | {part: part for part in parts.values()}
    out: dict[str, Painting] = {}
    for light, painting in given.items():
        if light not in by_name:
            names = ", ".join(repr(n) for n in parts) or "none"
            raise UsageError(f"--light-painting: no light named {light!r}; the lights are {names}")
        out[by_name[light]] = painting
    return out


def plan_job(
    options: SceneOptions,
    description: Description,
    *,
    paintings: Mapping[str, Painting],
    light_paintings: Mapping[str, Painting] | None = None,
    recipe_objects: Mapping[str, ObjectSettings] | None = None,
    cli_objects: Mapping[str, ObjectSettings] | None = None,
    frames: Sequence[int] | None = None,
    recipe: str | None = None,
) -> SceneJob:
    """The job of one ``bary-comp scene`` run: camera, resolution, frames, paintings, objects and
    passes, each checked against the scene; every problem is a :class:`BaryCompError` naming it."""
    camera = _camera(options, description)
    resolution = options.resolution or description.resolution
    chosen = tuple(frames) if frames is not None else description.frame_range
    sticky_camera = options.projection_camera if options.projection == Projection.sticky else None
    if sticky_camera is not None and sticky_camera not in description.cameras:
        cameras = ", ".join(repr(c) for c in description.cameras) or "none"
        raise InputError(
            f"--projection-camera: no camera named {sticky_camera!r}; the cameras are {cameras}", path=options.scene
        )
    objects = resolve_objects(description, recipe_objects or {}, cli_objects or {}, scene=options.scene, recipe=recipe)
    parts = light_pass_names([x.name for x in description.lights])
    own = _light_paintings(options, light_paintings or {}, parts)
    if own and options.lights != SceneLights.separate:
        raise UsageError("--light-painting gives a light its own T1: it needs --lights separate")
    every = {**paintings, **{f"T1_{part}": p for part, p in own.items()}}
    for painting in every.values():
        check_aspect(painting, resolution)
    passes = [
        PassSpec("T0", "painting", painting="T0"),
        PassSpec("T1", "painting", painting="T1"),
        PassSpec("W", "weight"),
    ]
    rig = options.light_rig
    if rig is None:
        unlit = not description.lights and not description.world_emits
        rig = LightRig.sun_arc if unlit and options.lights != SceneLights.separate else LightRig.none
    if options.lights == SceneLights.separate:
        if rig != LightRig.none:
            raise UsageError(
                "--lights separate splits W by the scene's own lights; the light rig's sun is none of them "
                "(give --light-rig none, or the scene lights of its own)"
            )
        if not parts and not description.world_emits:
            raise InputError(
                "--lights separate: the scene has no lights and its world emits no light", path=options.scene
            )
        for name, part in parts.items():
            passes.append(PassSpec(f"W_{part}", "weight", lights=(name,), world=False, light=part))
        if description.world_emits:
            passes.append(PassSpec(f"W_{WORLD}", "weight", lights=(), world=True, light=WORLD))
        for part in own:
            passes.append(PassSpec(f"T1_{part}", "painting", painting=f"T1_{part}", light=part))
    return SceneJob(
        options=options,
        description=description,
        camera=camera,
        resolution=resolution,
        frames=chosen,
        paintings=every,
        objects=objects,
        passes=tuple(passes),
        light_names={part: name for name, part in parts.items()},
        light_rig=rig,
    )


def describe_request(options: SceneOptions, frames: Sequence[int] | None) -> dict[str, Any]:
    return {
        "protocol": PROTOCOL,
        "action": "describe",
        "scene": os.path.abspath(options.scene),
        "camera": options.camera,
        "frames": None if frames is None else list(frames),
        "resolution": None if options.resolution is None else list(options.resolution),
    }


def projection_frame(job: SceneJob) -> int | None:
    """The frame a sticky projection projects from (the first rendered unless given)."""
    o = job.options
    if o.projection != Projection.sticky:
        return None
    return o.projection_frame if o.projection_frame is not None else job.frames[0]


def _render_settings(job: SceneJob, group: str) -> dict[str, Any]:
    o = job.options
    return {
        "engine": str(o.engine),
        "samples": o.samples_of(group),
        "seed": o.seed,
        "animated_seed": o.animated_seed,
        "pixel_filter_px": o.pixel_filter_px,
        "threads": o.threads,
        "caustics": o.caustics,
        "light_bounces": None,
    }


def _projection(job: SceneJob) -> dict[str, Any]:
    o = job.options
    if o.projection != Projection.sticky:
        return {"mode": str(Projection.camera), "camera": None, "frame": None}
    return {"mode": str(Projection.sticky), "camera": o.projection_camera or job.camera, "frame": projection_frame(job)}


def _objects_entry(job: SceneJob) -> dict[str, dict[str, Any]]:
    return {name: s.items() for name, s in job.objects.items()}


def render_request(job: SceneJob, passes: Sequence[tuple[PassSpec, Sequence[int]]], out_dir: str) -> dict[str, Any]:
    """The request that renders each pass at its frames into ``out_dir``, in one Blender: every
    pass carries its own ``samples`` and ``frames`` (the request's frames are all of them)."""
    labels = {p.painting for p, _ in passes if p.painting is not None}
    frames = sorted({f for _, fs in passes for f in fs})
    render = _render_settings(job, "T0")
    render["samples"] = job.options.samples
    return {
        "protocol": PROTOCOL,
        "action": "render",
        "scene": os.path.abspath(job.options.scene),
        "camera": job.camera,
        "frames": frames,
        "resolution": list(job.resolution),
        "render": render,
        "projection": _projection(job),
        "paintings": {label: job.paintings[label].entry() for label in sorted(labels)},
        "objects": _objects_entry(job),
        "backdrop": BACKDROP,
        "light_rig": job.rig_entry(),
        "passes": [{**p.entry(), "samples": job.options.samples_of(p.group), "frames": sorted(fs)} for p, fs in passes],
        "output": {"dir": os.path.abspath(out_dir)},
    }


def pass_settings(job: SceneJob, spec: PassSpec) -> dict[str, Any]:
    """What a pass's pixels depend on beside the scene's per-frame digests: the settings it is
    rendered with, its painting's bytes (T passes), its lights (W passes) and the objects'
    settings it reads (T passes do not read W's colour). No composite setting is here: a look
    change renders nothing."""
    render = {k: v for k, v in _render_settings(job, spec.group).items() if k != "threads"}
    out: dict[str, Any] = {
        "pass": spec.entry(),
        "render": render,
        "camera": job.camera,
        "resolution": list(job.resolution),
        "backdrop": BACKDROP,
    }
    if spec.kind == "painting":
        painting = job.paintings[spec.painting or ""]
        out["painting"] = {"digest": painting.digest, "colourspace": PROTOCOL_SPACES[painting.space]}
        out["projection"] = _projection(job)
        out["objects"] = {
            name: {k: v for k, v in s.items().items() if k != "colour"} for name, s in job.objects.items()
        }
    else:
        out["objects"] = _objects_entry(job)
        out["light_rig"] = job.rig_entry()
    return out
