"""``motion=ripple``: waves that move an object's shading normals, so its reflection trembles.

For an object whose ``bary_motion`` custom property (the proxy's glTF extras) is ``ripple``, the
mirror's Glossy and the Refraction of its T and W materials take their normal
from a Bump node over a Wave texture in the object's coordinates: bands of wavelength
``WAVELENGTH_PX`` pixels and height ``bary_amplitude_px`` pixels (both in metres at the object's
distance from the render camera at the first frame), travelling one wavelength every
``bary_period_frames`` frames (the Wave texture's phase driven by the frame). W's
Diffuse keeps the surface's own normal: the water's reflection trembles, its shading does not
stripe.
"""

from __future__ import annotations

import math
from typing import Any

WAVELENGTH_PX = 12.0
DEFAULT_AMPLITUDE_PX = 3.0  # as bary_comp/proxy/motion.py
DEFAULT_PERIOD_FRAMES = 48.0
# (from 4.0 a new Glossy BSDF is an Anisotropic one by its bl_idname)
NORMAL_BSDFS = ("ShaderNodeBsdfGlossy", "ShaderNodeBsdfAnisotropic", "ShaderNodeBsdfRefraction")


def is_ripple(obj: Any) -> bool:
    return str(obj.get("bary_motion", "")).lower() == "ripple"


def _metres_per_px(obj: Any, camera: Any, size: tuple[int, int]) -> float:
    """About one pixel's size in metres at the object's origin seen from ``camera`` (the
    sensor's fit taken as the frame's larger side, Blender's default)."""
    if camera.data.type == "ORTHO":
        return camera.data.ortho_scale / max(size)
    distance = (obj.matrix_world.translation - camera.matrix_world.translation).length
    return 2.0 * distance * math.tan(0.5 * camera.data.angle) / max(size)


def add_ripple(material: Any, obj: Any, camera: Any, size: tuple[int, int]) -> None:
    """Give ``material``'s BSDFs the rippled normal when ``obj`` ripples (else nothing)."""
    if not is_ripple(obj):
        return
    amplitude_px = float(obj.get("bary_amplitude_px", DEFAULT_AMPLITUDE_PX) or DEFAULT_AMPLITUDE_PX)
    period = float(obj.get("bary_period_frames", DEFAULT_PERIOD_FRAMES) or DEFAULT_PERIOD_FRAMES)
    metres = _metres_per_px(obj, camera, size)
    tree = material.node_tree
    coordinates = tree.nodes.new("ShaderNodeTexCoord")
    wave = tree.nodes.new("ShaderNodeTexWave")
    wave.wave_type = "RINGS"  # rings about the object's origin, as a stone's on a pond
    wave.wave_profile = "SIN"
    tree.links.new(coordinates.outputs["Object"], wave.inputs["Vector"])
    # the Wave texture's bands are 1/scale apart in its vector's units (object space, scaled)
    scale = max(obj.matrix_world.to_scale()) or 1.0
    wave.inputs["Scale"].default_value = 1.0 / (WAVELENGTH_PX * metres / scale)
    for name in ("Distortion", "Detail"):
        wave.inputs[name].default_value = 0.0
    bump = tree.nodes.new("ShaderNodeBump")
    bump.inputs["Strength"].default_value = 1.0
    bump.inputs["Distance"].default_value = amplitude_px * metres
    tree.links.new(wave.outputs["Fac"], bump.inputs["Height"])
    # the phase follows the frame through a driver of a simple expression (Blender evaluates
    # those without Python, so with auto-run off too; 5.0 renders keyed node sockets of a
    # material made after load as keyed at the first frame)
    driver = wave.inputs["Phase Offset"].driver_add("default_value").driver
    driver.type = "SCRIPTED"
    driver.expression = f"frame * {2.0 * math.pi / period!r}"
    for node in tree.nodes:
        if node.bl_idname in NORMAL_BSDFS:
            tree.links.new(bump.outputs["Normal"], node.inputs["Normal"])
