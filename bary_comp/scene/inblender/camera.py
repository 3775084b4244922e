"""How a camera maps a point in its own space to the painting's (u, v), as Blender's camera does.

A point (x, y, z) in the camera object's space (the camera looks down -Z, x right, y up) lands at

    u = 0.5 + (x / -z * scale - shift_x) * fit_x
    v = 0.5 + (y / -z * scale - shift_y) * fit_y

for a perspective camera (``scale = lens / sensor``), and with ``x`` and ``y`` in place of
``x / -z`` and ``y / -z`` for an orthographic one (``scale = 1 / ortho_scale``). The sensor (and
the shift, and the orthographic scale) spans the fitted dimension of the frame: the width for
``HORIZONTAL`` fit, the height for ``VERTICAL``, the larger of the two for ``AUTO`` (whose size is
always ``sensor_width``), so ``fit_x, fit_y`` is ``1, aspect`` or ``1 / aspect, 1`` with
``aspect`` the frame's width over its height in square units (pixel aspect included). This is
Blender's own view plane (BKE_camera_params_compute_viewplane), (u, v) in [0, 1] over the frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .errors import SceneError


@dataclass(frozen=True)
class ViewParams:
    ortho: bool
    scale: float
    shift_x: float
    shift_y: float
    fit_x: float
    fit_y: float

    def uv(self, x: float, y: float, z: float) -> tuple[float, float]:
        """(u, v) of a point in camera space (used by tests and by nothing that renders)."""
        px, py = (x, y) if self.ortho else (x / -z, y / -z)
        return (
            0.5 + (px * self.scale - self.shift_x) * self.fit_x,
            0.5 + (py * self.scale - self.shift_y) * self.fit_y,
        )


def frame_size(scene: Any, resolution: tuple[int, int] | None = None) -> tuple[int, int]:
    """The render's size in pixels (the request's, else the scene's with its percentage)."""
    if resolution is not None:
        return resolution
    render = scene.render
    percent = render.resolution_percentage / 100.0
    return (max(1, int(render.resolution_x * percent)), max(1, int(render.resolution_y * percent)))


def aspect(scene: Any, size: tuple[int, int]) -> float:
    render = scene.render
    return (size[0] * render.pixel_aspect_x) / (size[1] * render.pixel_aspect_y)


def view_params(camera: Any, scene: Any, size: tuple[int, int]) -> ViewParams:
    data = camera.data
    if data.type == "PANO":
        raise SceneError(
            "a panoramic camera cannot project a painting; use a perspective or orthographic one", object=camera.name
        )
    frame_aspect = aspect(scene, size)
    fit = data.sensor_fit
    if fit == "AUTO":
        sensor = data.sensor_width
        fit = "HORIZONTAL" if frame_aspect >= 1.0 else "VERTICAL"
    else:
        sensor = data.sensor_width if fit == "HORIZONTAL" else data.sensor_height
    ortho = data.type == "ORTHO"
    scale = 1.0 / data.ortho_scale if ortho else data.lens / sensor
    fit_x, fit_y = (1.0, frame_aspect) if fit == "HORIZONTAL" else (1.0 / frame_aspect, 1.0)
    return ViewParams(ortho, scale, data.shift_x, data.shift_y, fit_x, fit_y)


def find_camera(scene: Any, name: str | None, what: str = "render camera") -> Any:
    """The camera object ``name`` (None: the scene's camera); an error naming the cameras there are."""
    import bpy

    if name is None:
        if scene.camera is None:
            cameras = sorted(o.name for o in scene.objects if o.type == "CAMERA")
            hint = f"name one of {cameras}" if cameras else "add a camera to the scene"
            raise SceneError(f"the scene has no active camera ({what}); {hint}")
        return scene.camera
    camera = bpy.data.objects.get(name)
    if camera is None or camera.name not in scene.objects:
        cameras = sorted(o.name for o in scene.objects if o.type == "CAMERA")
        raise SceneError(f"no such object in the scene ({what}); its cameras are {cameras}", object=name)
    if camera.type != "CAMERA":
        raise SceneError(f"is a {camera.type.lower()}, not a camera ({what})", object=name)
    return camera


def uniform_scale(camera: Any) -> float:
    """The camera object's scale; Blender renders a scaled camera as an unscaled one, so the
    projection divides it out (an orthographic camera's space is in scaled units). A scale that
    differs between axes distorts the Texture Coordinate node's camera space: an error."""
    scale = camera.matrix_world.to_scale()
    if max(scale) - min(scale) > 1e-4 * max(scale):
        raise SceneError(
            f"the camera is scaled unevenly ({tuple(round(s, 4) for s in scale)}); apply its scale (Ctrl-A) first",
            object=camera.name,
        )
    return float(scale[0])
