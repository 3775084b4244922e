"""The light rig (docs/scene-protocol.md, "Light rig"): a key sun added for the W passes.

``sun-arc``: a sun of strength pi (a white surface facing it has W = 1), sharp (angle 0), that
moves over the frames ``first_frame`` to ``last_frame`` (s from 0 to 1) on an arc in front of the
render camera: azimuth from ``AZIMUTH_FROM_DEG`` (the camera's left) to ``AZIMUTH_TO_DEG`` (its
right), 0 being behind the camera, measured about world Z from the camera's horizontal view
direction at the first frame; elevation ``ELEVATION_LOW_DEG`` at both ends rising to
``ELEVATION_HIGH_DEG`` halfway (``low + (high - low) * sin(pi * s)``). One key per frame, so every
rendered frame has its sun exactly. T passes hide every light, the rig's too.
"""

from __future__ import annotations

import math
from typing import Any

import bpy
from mathutils import Vector

from .protocol import LightRig

SUN_NAME = "bary_sun_arc"
STRENGTH = math.pi
AZIMUTH_FROM_DEG = -60.0
AZIMUTH_TO_DEG = 60.0
ELEVATION_LOW_DEG = 20.0
ELEVATION_HIGH_DEG = 60.0


def arc_angles_deg(frame: int, rig: LightRig) -> tuple[float, float]:
    """The sun's azimuth and elevation at ``frame``, in degrees."""
    span = rig.last_frame - rig.first_frame
    s = 0.5 if span == 0 else min(max((frame - rig.first_frame) / span, 0.0), 1.0)
    azimuth = AZIMUTH_FROM_DEG + (AZIMUTH_TO_DEG - AZIMUTH_FROM_DEG) * s
    elevation = ELEVATION_LOW_DEG + (ELEVATION_HIGH_DEG - ELEVATION_LOW_DEG) * math.sin(math.pi * s)
    return azimuth, elevation


def _axes(camera: Any) -> tuple[Vector, Vector]:
    """The camera's horizontal view direction and its right, in the world's XY plane."""
    forward = camera.matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))
    flat = Vector((forward.x, forward.y, 0.0))
    if flat.length < 1e-6:  # looking straight down or up: its up vector gives the direction
        up = camera.matrix_world.to_3x3() @ Vector((0.0, 1.0, 0.0))
        flat = Vector((up.x, up.y, 0.0)) * (1.0 if forward.z < 0 else -1.0)
    flat.normalize()
    return flat, Vector((flat.y, -flat.x, 0.0))


def sun_direction(frame: int, rig: LightRig, camera: Any) -> Vector:
    """The unit vector towards the sun at ``frame``."""
    azimuth, elevation = (math.radians(a) for a in arc_angles_deg(frame, rig))
    forward, right = _axes(camera)
    horizontal = -math.cos(azimuth) * forward + math.sin(azimuth) * right
    return (math.cos(elevation) * horizontal + Vector((0.0, 0.0, math.sin(elevation)))).normalized()


def add_rig(scene: Any, rig: LightRig | None, camera: Any) -> Any:
    """Add the rig's sun to ``scene``, keyed at every frame of its arc; the object, or None."""
    if rig is None:
        return None
    data = bpy.data.lights.new(SUN_NAME, "SUN")
    data.energy = STRENGTH
    data.angle = 0.0
    data.color = (1.0, 1.0, 1.0)
    sun = bpy.data.objects.new(SUN_NAME, data)
    scene.collection.objects.link(sun)
    sun.rotation_mode = "QUATERNION"
    for frame in range(rig.first_frame, rig.last_frame + 1):
        # a sun shines along its local -Z: its +Z points at the sun
        sun.rotation_quaternion = sun_direction(frame, rig, camera).to_track_quat("Z", "Y")
        sun.keyframe_insert("rotation_quaternion", frame=frame)
    return sun
