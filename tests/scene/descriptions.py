"""Scene descriptions made by hand, as the scene script's describe would answer."""

from __future__ import annotations

from bary_comp.scene.describe import Description, description_of


def describe_result(**fields) -> dict:
    frames = range(fields.pop("frame_start", 1), fields.pop("frame_end", 3) + 1)
    result = {
        "protocol": 1,
        "ok": True,
        "blender": "5.0.1",
        "features": {"light_groups": True},
        "frame_start": frames[0],
        "frame_end": frames[-1],
        "fps": 24.0,
        "resolution": [64, 36],
        "camera": "Camera",
        "cameras": ["Camera", "Side"],
        "objects": [
            {"name": "Floor", "type": "MESH", "properties": {"bary_reflection": 0.6}},
            {"name": "Ball", "type": "MESH", "properties": {}},
        ],
        "lights": [{"name": "key light", "type": "SUN"}, {"name": "rim", "type": "AREA"}],
        "world_emits": True,
        "digests": {
            "geometry": {str(f): f"g{f}" for f in frames},
            "lighting": {str(f): f"l{f}" for f in frames},
        },
    }
    result.update(fields)
    return result


def description(**fields) -> Description:
    return description_of(describe_result(**fields), "scene.blend")
