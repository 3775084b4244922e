"""What ``build_proxy`` returns: a proxy is data (meshes as numpy arrays, a camera, per-object
settings) before it is a file (``bary_comp.proxy.gltf``, ``usd``, ``blend``)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from bary_comp.objects import ObjectSettings, Shape
from bary_comp.proxy.camera import Camera
from bary_comp.settings import DEFAULT_CELL_PX, DEFAULT_FOV_DEG, DEFAULT_TILT_DEG, Completion


@dataclass(frozen=True)
class ProxyOptions:
    """How masks become a proxy (the ``bary-comp proxy`` options)."""

    order: tuple[str, ...] | None = None  # nearest first; None: the source's (a PSD's layers)
    objects: Mapping[str, ObjectSettings] = field(default_factory=dict)  # --object, over the source's
    ignore: tuple[str, ...] = ()  # objects left out
    labels: str | None = None  # the TOML naming a label image's colours
    fov_deg: float = DEFAULT_FOV_DEG
    tilt_deg: float = DEFAULT_TILT_DEG
    orthographic: bool = False
    cell_px: int = DEFAULT_CELL_PX
    completion: Completion = Completion.hull
    fps: float = 24.0  # the frame rate that period_frames counts in (glTF animations are in seconds)


@dataclass(frozen=True)
class ProxyObject:
    """One object's mesh: world-space vertices (metres, +Y up), faces facing the camera."""

    name: str
    settings: ObjectSettings  # resolved: shape, relief_px and round as built, and every key given
    vertices: np.ndarray  # N x 3 float64, world space
    faces: np.ndarray  # M x 3 int64
    normals: np.ndarray  # N x 3 float64, unit
    image_points: np.ndarray  # N x 2 float64: where each vertex lands in the image (x, y pixels)
    origin: np.ndarray  # 3: the node's position, the object's base (lowest outline point) at its depth
    region: np.ndarray  # H x W bool: the pixels the mesh covers, its mask completed behind nearer ones
    depth_m: float | None  # camera depth of its outline; None for a ground
    standing: bool  # whether it stands on a ground
    heights_px: np.ndarray  # the relief's height in pixels at each pixel of box (zeros: flat, ground)
    box: tuple[int, int, int, int]  # y0, y1, x0, x1 of heights_px in the image

    @property
    def shape(self) -> Shape:
        return self.settings.shape or Shape.INFLATE


@dataclass(frozen=True)
class Proxy:
    """Meshes nearest first, the camera they are registered to, and what the build noticed."""

    source: str
    camera: Camera
    objects: tuple[ProxyObject, ...]
    notes: tuple[str, ...] = ()
    fps: float = 24.0

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects)

    def object(self, name: str) -> ProxyObject:
        return next(o for o in self.objects if o.name == name)

    @property
    def triangles(self) -> int:
        return sum(len(o.faces) for o in self.objects)
