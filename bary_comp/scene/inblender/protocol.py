"""The request bary-comp sends, the result and the progress events the script answers with.

docs/scene-protocol.md is the contract; this module reads a request into plain frozen dataclasses
(checked once, here) and writes results and events. It imports nothing of Blender, so the add-on
builds its requests with the same types.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from .errors import SceneError

#: The pass name part of the world's own W (``W_world``).
WORLD = "world"
_OUTSIDE_NAME = re.compile(r"[^A-Za-z0-9_.-]")


def light_pass_names(names: Sequence[str]) -> dict[str, str]:
    """The pass name part of each light (``W_<part>``), in the scene's order: every character
    outside ``A-Z a-z 0-9 _ . -`` becomes ``_``, and a name then taken (by an earlier light, or
    ``world``, the world's own) gets ``-2``, ``-3`` ...: ``"key light"`` is ``key_light``. The
    one rule for bary-comp and the add-on (docs/scene-protocol.md)."""
    taken = {WORLD}
    out: dict[str, str] = {}
    for name in names:
        base = _OUTSIDE_NAME.sub("_", name) or "_"
        part, n = base, 1
        while part in taken:
            n += 1
            part = f"{base}-{n}"
        taken.add(part)
        out[name] = part
    return out


PROTOCOL = 1
EVENT_PREFIX = "@bary-comp "
ENGINES = ("cycles", "eevee")
PROJECTIONS = ("camera", "sticky")
BACKDROPS = ("painting", "transparent")
PASS_KINDS = ("painting", "weight")
LIGHT_RIGS = ("sun-arc",)
SCENE_SUFFIXES = (".blend", ".glb", ".gltf", ".obj", ".fbx", ".usd", ".usda", ".usdc", ".usdz")


@dataclass(frozen=True)
class RenderSettings:
    engine: str = "cycles"
    samples: int = 16
    seed: int = 0
    animated_seed: bool = False
    pixel_filter_px: float = 1.5
    threads: int = 0  # 0: as many as the machine has
    caustics: bool = False
    light_bounces: int | None = None  # None: the scene's own


@dataclass(frozen=True)
class Projection:
    mode: str = "camera"  # camera: the render camera at each frame; sticky: a camera at a frame
    camera: str | None = None  # sticky: the projection camera (None: the render camera)
    frame: int | None = None  # sticky: the projection frame (None: the first frame rendered)


@dataclass(frozen=True)
class Painting:
    path: str
    colourspace: str = "sRGB"


@dataclass(frozen=True)
class Look:
    """One object's resolved settings (bary_comp/objects.py's scene keys)."""

    reflection: float = 0.0  # k_s
    transmission: float = 0.0  # t
    ior: float = 1.45  # eta
    fresnel: bool = False  # the mirror weighed by Fresnel's term of eta instead of k_s
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)  # W's diffuse albedo, linear


@dataclass(frozen=True)
class LightRig:
    """A light added to the W passes (rig.py): its kind and the frames its motion spans."""

    kind: str  # sun-arc
    first_frame: int
    last_frame: int


@dataclass(frozen=True)
class PassSpec:
    name: str
    kind: str  # painting | weight
    painting: str | None = None  # painting: the key in Request.paintings
    lights: tuple[str, ...] | None = None  # weight: light object names; None: every light
    world: bool = True  # weight: the world's light too
    samples: int | None = None  # over render.samples
    frames: tuple[int, ...] | None = None  # a subset of the request's frames, over them


@dataclass(frozen=True)
class Request:
    action: str
    scene: str
    camera: str | None = None
    frames: tuple[int, ...] | None = None
    resolution: tuple[int, int] | None = None
    render: RenderSettings = RenderSettings()
    projection: Projection = Projection()
    paintings: dict[str, Painting] = field(default_factory=dict)
    objects: dict[str, Look] = field(default_factory=dict)
    backdrop: str = "painting"
    passes: tuple[PassSpec, ...] = ()
    output_dir: str | None = None
    light_rig: LightRig | None = None


def _bad(message: str) -> SceneError:
    return SceneError(f"request: {message}")


def _get(table: dict, key: str, kind: type | tuple[type, ...], where: str, default: Any = None) -> Any:
    value = table.get(key, default)
    if value is None:
        return default
    if isinstance(value, bool) and kind in (int, float, (int, float)):
        raise _bad(f"{where}{key} must be a number, not {value!r}")
    if not isinstance(value, kind):
        raise _bad(f"{where}{key} has the wrong type ({type(value).__name__}: {value!r})")
    return value


def _choice(value: str, choices: tuple[str, ...], what: str) -> str:
    if value not in choices:
        raise _bad(f"{what} must be one of {', '.join(choices)}, not {value!r}")
    return value


def _render(table: dict) -> RenderSettings:
    where = "render."
    settings = RenderSettings(
        engine=_choice(_get(table, "engine", str, where, "cycles"), ENGINES, "render.engine"),
        samples=_get(table, "samples", int, where, 16),
        seed=_get(table, "seed", int, where, 0),
        animated_seed=_get(table, "animated_seed", bool, where, False),
        pixel_filter_px=float(_get(table, "pixel_filter_px", (int, float), where, 1.5)),
        threads=_get(table, "threads", int, where, 0),
        caustics=_get(table, "caustics", bool, where, False),
        light_bounces=_get(table, "light_bounces", int, where, None),
    )
    if settings.samples < 1:
        raise _bad(f"render.samples must be >= 1, not {settings.samples}")
    if not (math.isfinite(settings.pixel_filter_px) and settings.pixel_filter_px >= 0.01):
        raise _bad(f"render.pixel_filter_px must be >= 0.01, not {settings.pixel_filter_px}")
    if settings.threads < 0 or (settings.light_bounces is not None and settings.light_bounces < 0):
        raise _bad("render.threads and render.light_bounces must be >= 0")
    return settings


def _look(name: str, table: dict) -> Look:
    where = f"objects.{name}."
    colour = table.get("colour", [1.0, 1.0, 1.0])
    if isinstance(colour, int | float) and not isinstance(colour, bool):
        colour = [colour] * 3
    if not (isinstance(colour, list) and len(colour) == 3 and all(isinstance(c, int | float) for c in colour)):
        raise _bad(f"{where}colour must be three numbers, not {colour!r}")
    look = Look(
        reflection=float(_get(table, "reflection", (int, float), where, 0.0)),
        transmission=float(_get(table, "transmission", (int, float), where, 0.0)),
        ior=float(_get(table, "ior", (int, float), where, 1.45)),
        fresnel=_get(table, "fresnel", bool, where, False),
        colour=(float(colour[0]), float(colour[1]), float(colour[2])),
    )
    for key, value, ok in (
        ("reflection", look.reflection, 0.0 <= look.reflection <= 1.0),
        ("transmission", look.transmission, 0.0 <= look.transmission <= 1.0),
        ("ior", look.ior, look.ior > 0.0 and math.isfinite(look.ior)),
    ):
        if not ok:
            raise SceneError(
                f"{key} {value:g} is out of range (reflection, transmission in [0, 1]; ior > 0)", object=name
            )
    if min(look.colour) < 0 or not all(math.isfinite(c) for c in look.colour):
        raise SceneError(f"colour {list(look.colour)} must be three finite values >= 0", object=name)
    return look


def _pass(table: Any, paintings: dict[str, Painting]) -> PassSpec:
    if not isinstance(table, dict):
        raise _bad(f"a pass must be a table, not {table!r}")
    name = _get(table, "name", str, "passes.", "")
    if not name or "/" in name or name.startswith("."):
        raise _bad(f"pass name {name!r} is no folder name")
    kind = _choice(_get(table, "kind", str, f"passes.{name}.", ""), PASS_KINDS, f"passes.{name}.kind")
    painting = _get(table, "painting", str, f"passes.{name}.", None)
    if kind == "painting" and painting not in paintings:
        raise _bad(f"pass {name} names painting {painting!r}, which paintings has not")
    lights = table.get("lights")
    if lights is not None and not (isinstance(lights, list) and all(isinstance(x, str) for x in lights)):
        raise _bad(f"passes.{name}.lights must be null or a list of light names")
    samples = _get(table, "samples", int, f"passes.{name}.", None)
    if samples is not None and samples < 1:
        raise _bad(f"passes.{name}.samples must be >= 1, not {samples}")
    frames = table.get("frames")
    if frames is not None and not (
        isinstance(frames, list) and frames and all(isinstance(f, int) and not isinstance(f, bool) for f in frames)
    ):
        raise _bad(f"passes.{name}.frames must be null or a list of frame numbers, not {frames!r}")
    return PassSpec(
        name=name,
        kind=kind,
        painting=painting,
        lights=None if lights is None else tuple(lights),
        world=_get(table, "world", bool, f"passes.{name}.", True),
        samples=samples,
        frames=None if frames is None else tuple(frames),
    )


def _light_rig(table: Any) -> LightRig | None:
    if table is None:
        return None
    if not isinstance(table, dict):
        raise _bad(f"light_rig must be null or a table, not {table!r}")
    where = "light_rig."
    rig = LightRig(
        kind=_choice(_get(table, "kind", str, where, ""), LIGHT_RIGS, "light_rig.kind"),
        first_frame=_get(table, "first_frame", int, where, 1),
        last_frame=_get(table, "last_frame", int, where, 1),
    )
    if rig.last_frame < rig.first_frame:
        raise _bad(f"light_rig.last_frame {rig.last_frame} is before first_frame {rig.first_frame}")
    return rig


def parse_request(data: Any) -> Request:
    """The request's JSON value as a :class:`Request`, every key checked."""
    if not isinstance(data, dict):
        raise _bad("the request is not a JSON object")
    if data.get("protocol", PROTOCOL) != PROTOCOL:
        raise _bad(f"protocol {data.get('protocol')!r}; this script speaks protocol {PROTOCOL}")
    action = _choice(_get(data, "action", str, "", ""), ("describe", "render"), "action")
    scene = _get(data, "scene", str, "", "")
    if not scene:
        raise _bad("scene is missing")
    frames = data.get("frames")
    if frames is not None and not (
        isinstance(frames, list) and all(isinstance(f, int) and not isinstance(f, bool) for f in frames)
    ):
        raise _bad(f"frames must be null or a list of frame numbers, not {frames!r}")
    resolution = data.get("resolution")
    if resolution is not None and not (
        isinstance(resolution, list) and len(resolution) == 2 and all(isinstance(r, int) and r > 0 for r in resolution)
    ):
        raise _bad(f"resolution must be null or [width, height] in pixels, not {resolution!r}")
    projection = _get(data, "projection", dict, "", {})
    paintings = {}
    for key, table in _get(data, "paintings", dict, "", {}).items():
        if not isinstance(table, dict) or not table.get("path"):
            raise _bad(f"paintings.{key} must be a table with a path")
        where = f"paintings.{key}."
        paintings[key] = Painting(_get(table, "path", str, where, ""), _get(table, "colourspace", str, where, "sRGB"))
    passes = tuple(_pass(p, paintings) for p in _get(data, "passes", list, "", []))
    names = [p.name for p in passes]
    if len(set(names)) != len(names):
        raise _bad(f"pass names repeat: {names}")
    output = _get(data, "output", dict, "", {})
    request = Request(
        action=action,
        scene=scene,
        camera=_get(data, "camera", str, "", None),
        frames=None if frames is None else tuple(frames),
        resolution=None if resolution is None else (resolution[0], resolution[1]),
        render=_render(_get(data, "render", dict, "", {})),
        projection=Projection(
            mode=_choice(_get(projection, "mode", str, "projection.", "camera"), PROJECTIONS, "projection.mode"),
            camera=_get(projection, "camera", str, "projection.", None),
            frame=_get(projection, "frame", int, "projection.", None),
        ),
        paintings=paintings,
        objects={name: _look(name, look) for name, look in _get(data, "objects", dict, "", {}).items()},
        backdrop=_choice(_get(data, "backdrop", str, "", "painting"), BACKDROPS, "backdrop"),
        passes=passes,
        output_dir=_get(output, "dir", str, "output.", None),
        light_rig=_light_rig(data.get("light_rig")),
    )
    if action == "render" and (not request.output_dir or not passes):
        raise _bad("a render needs output.dir and at least one pass")
    for spec in passes:
        if spec.frames is not None and request.frames is not None and not set(spec.frames) <= set(request.frames):
            raise _bad(f"passes.{spec.name}.frames names frames the request's frames have not")
    return request


def read_request(path: str) -> Request:
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except (OSError, ValueError) as exc:
        raise SceneError(f"cannot read the request: {exc}", path=path) from None
    return parse_request(data)


def write_result(path: str, result: dict[str, Any]) -> None:
    """The result JSON, written whole to a temporary name and renamed into place."""
    result = {"protocol": PROTOCOL, **result}
    temp = f"{path}.{os.getpid()}.tmp"
    with open(temp, "w", encoding="utf-8") as handle:
        json.dump(result, handle, indent=1, sort_keys=False)
    os.replace(temp, path)


def emit(event: str, **fields: Any) -> None:
    """One progress event on stdout, flushed (the outside reads them as they come)."""
    sys.stdout.write(EVENT_PREFIX + json.dumps({"event": event, **fields}) + "\n")
    sys.stdout.flush()


def error_result(error: SceneError, detail: str | None = None) -> dict[str, Any]:
    return {
        "ok": False,
        "error": str(error),
        "path": error.path,
        "object": error.object,
        "frame": error.frame,
        "detail": detail,
    }
