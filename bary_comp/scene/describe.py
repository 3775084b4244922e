"""What a scene holds, as the script's ``describe`` answers (docs/scene-protocol.md), checked.

A :class:`Description` is read from the result once and used for everything the outside decides
before a render: the frames, the camera, the resolution, the objects and lights, and the
per-frame digests the cache keys on.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from bary_comp.errors import BlenderFailed


@dataclass(frozen=True)
class SceneObject:
    name: str
    type: str
    properties: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class SceneLight:
    name: str
    type: str


@dataclass(frozen=True)
class Description:
    """The scene as Blender read it."""

    blender: str  # Blender's version, "3.4.1"
    frame_start: int
    frame_end: int
    fps: float
    resolution: tuple[int, int]
    camera: str | None  # the scene's camera (None: it has none)
    cameras: tuple[str, ...]
    objects: tuple[SceneObject, ...]
    lights: tuple[SceneLight, ...]
    world_emits: bool
    geometry: Mapping[int, str]  # per frame: what T0 and T1 depend on
    lighting: Mapping[int, str]  # per frame: what W depends on beside the geometry
    features: Mapping[str, Any] = field(default_factory=dict)
    files: tuple[str, ...] = ()  # the files the scene was read from (empty: not reported)

    @property
    def frame_range(self) -> tuple[int, ...]:
        return tuple(range(self.frame_start, self.frame_end + 1))

    @property
    def object_names(self) -> list[str]:
        return [o.name for o in self.objects]


def _need(data: Mapping[str, Any], key: str, kind: type | tuple[type, ...], source: str) -> Any:
    value = data.get(key)
    if not isinstance(value, kind) or isinstance(value, bool):
        raise BlenderFailed(f"the scene script's description of {source} has no valid {key!r} ({value!r})")
    return value


def _digests(data: Mapping[str, Any], which: str, source: str) -> dict[int, str]:
    table = _need(_need(data, "digests", dict, source), which, dict, source)
    try:
        return {int(frame): str(digest) for frame, digest in table.items()}
    except ValueError:
        raise BlenderFailed(f"the scene script's {which} digests of {source} are not keyed by frame numbers") from None


def description_of(data: Mapping[str, Any], source: str) -> Description:
    """The :class:`Description` in a describe result; a malformed one is the script's failure."""
    resolution = _need(data, "resolution", list, source)
    if len(resolution) != 2 or not all(isinstance(v, int) and v > 0 for v in resolution):
        raise BlenderFailed(f"the scene script's description of {source} has no valid resolution ({resolution!r})")
    objects = tuple(
        SceneObject(str(o["name"]), str(o.get("type", "MESH")), dict(o.get("properties") or {}))
        for o in _need(data, "objects", list, source)
    )
    lights = tuple(SceneLight(str(x["name"]), str(x.get("type", ""))) for x in _need(data, "lights", list, source))
    camera = data.get("camera")
    return Description(
        blender=str(_need(data, "blender", str, source)),
        frame_start=_need(data, "frame_start", int, source),
        frame_end=_need(data, "frame_end", int, source),
        fps=float(_need(data, "fps", (int, float), source)),
        resolution=(resolution[0], resolution[1]),
        camera=camera if isinstance(camera, str) else None,
        cameras=tuple(str(c) for c in data.get("cameras") or ()),
        objects=objects,
        lights=lights,
        world_emits=bool(data.get("world_emits", False)),
        geometry=_digests(data, "geometry", source),
        lighting=_digests(data, "lighting", source),
        features=dict(data.get("features") or {}),
        files=tuple(str(f) for f in data.get("files") or ()),
    )
