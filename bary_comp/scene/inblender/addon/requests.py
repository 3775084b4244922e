"""The request the add-on sends main.py for the scene as the panel sets it up (the protocol's
types check it before anything starts)."""

from __future__ import annotations

from typing import Any

import bpy

from .. import describe, protocol
from ..passes import GEOMETRY_TYPES
from ..protocol import WORLD, light_pass_names
from .properties import DEFAULTS


def _look(obj: Any) -> dict[str, Any]:
    look = {key: obj.get("bary_" + key, value) for key, value in DEFAULTS.items()}
    colour = look["colour"]
    look["colour"] = [float(c) for c in colour] if hasattr(colour, "__len__") else [float(colour)] * 3
    look["fresnel"] = bool(look["fresnel"])
    return {key: (float(v) if key in ("reflection", "transmission", "ior") else v) for key, v in look.items()}


def build(scene: Any, blend: str, passes_dir: str) -> dict[str, Any]:
    """The render request for ``scene`` saved as ``blend``, its passes into ``passes_dir``."""
    settings = scene.bary_comp
    paintings = {
        key: {"path": bpy.path.abspath(path), "colourspace": settings.colourspace}
        for key, path in (("T0", settings.t0_painting), ("T1", settings.t1_painting))
    }
    passes: list[dict[str, Any]] = [
        {"name": "T0", "kind": "painting", "painting": "T0"},
        {"name": "T1", "kind": "painting", "painting": "T1"},
        {"name": "W", "kind": "weight", "lights": None, "world": True},
    ]
    if settings.lights_separate:
        lights = sorted(o.name for o in scene.objects if o.type == "LIGHT")
        for light, part in light_pass_names(lights).items():
            passes.append({"name": f"W_{part}", "kind": "weight", "lights": [light], "world": False})
        if describe.world_emits(scene):
            passes.append({"name": f"W_{WORLD}", "kind": "weight", "lights": [], "world": True})
    camera = settings.projection_camera
    request = {
        "protocol": protocol.PROTOCOL,
        "action": "render",
        "scene": blend,
        "camera": None,
        "frames": list(range(scene.frame_start, scene.frame_end + 1)),
        "render": {
            "engine": settings.engine,
            "samples": settings.samples,
            "pixel_filter_px": scene.cycles.filter_width if hasattr(scene, "cycles") else 1.5,
            "caustics": settings.caustics,
        },
        "projection": {
            "mode": settings.projection,
            "camera": camera.name if camera is not None else None,
            "frame": settings.projection_frame,
        },
        "paintings": paintings,
        "objects": {o.name: _look(o) for o in scene.objects if o.type in GEOMETRY_TYPES},
        "backdrop": "painting",
        "passes": passes,
        "output": {"dir": passes_dir},
    }
    protocol.parse_request(request)  # a setting out of range is an error before anything starts
    return request
