"""``build_proxy(masks_path, options) -> Proxy``: masks in, registered bas-relief meshes out.

Every vertex is an image point carried along its camera ray to its depth ("anamorphic"), so each
object's silhouette from the camera is its outline by construction, whatever its depth and relief.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace

import numpy as np
from scipy import ndimage
from skimage.morphology import convex_hull_image

from bary_comp.errors import InputError, UsageError
from bary_comp.objects import Motion, ObjectSettings, Shape, check_names
from bary_comp.proxy import depth as depth_order
from bary_comp.proxy.camera import Camera
from bary_comp.proxy.masks import INSIDE, MaskSet, is_psd, read_label_image, read_mask_folder
from bary_comp.proxy.model import Proxy, ProxyObject, ProxyOptions
from bary_comp.proxy.motion import DEFAULT_AMPLITUDE_PX, DEFAULT_PERIOD_FRAMES
from bary_comp.proxy.outline import bounding_box, outline_polygon, triangulate
from bary_comp.proxy.psd import read_psd
from bary_comp.proxy.relief import half_width_px, inflate
from bary_comp.settings import Completion

#: How near (pixels) an object's lowest pixels must come to a ground's for it to stand there.
STAND_PX = 2
#: An orthographic camera stands back so the nearest vertex is at least this deep (metres).
NEAREST_M = 0.5


def read_masks(path: str, options: ProxyOptions) -> MaskSet:
    """The masks at ``path``: a folder, a PSD, or a label image named by ``options.labels``."""
    if not os.path.exists(path):
        raise InputError("not found", path=path)
    if os.path.isdir(path):
        if options.labels is not None:
            raise UsageError("--labels names the colours of a label image, not of a folder of masks")
        masks = read_mask_folder(path)
    elif is_psd(path):
        if options.labels is not None:
            raise UsageError("--labels names the colours of a label image, not of a PSD's layers")
        masks = read_psd(path)
    elif options.labels is not None:
        masks = read_label_image(path, options.labels)
    else:
        raise InputError(
            "MASKS is a folder of mask images, a layered PSD, or a label image with --labels naming its colours",
            path=path,
        )
    if options.ignore:
        check_names(dict.fromkeys(options.ignore), list(masks.names), "--ignore")
        masks = masks.without(set(options.ignore))
        if not masks.names:
            raise UsageError("--ignore leaves no object")
    return masks


def _resolve_settings(masks: MaskSet, options: ProxyOptions) -> dict[str, ObjectSettings]:
    check_names(options.objects, list(masks.names), "--object")
    out: dict[str, ObjectSettings] = {}
    for name in masks.names:
        settings = ObjectSettings(shape=Shape.INFLATE).merged(masks.settings.get(name, ObjectSettings()))
        settings = settings.merged(options.objects.get(name, ObjectSettings()))
        if settings.motion not in (None, Motion.NONE):
            # The motion's defaults go into the file, so the scene stage moves it as the glTF's keys do.
            settings = replace(
                settings,
                amplitude_px=DEFAULT_AMPLITUDE_PX if settings.amplitude_px is None else settings.amplitude_px,
                period_frames=DEFAULT_PERIOD_FRAMES if settings.period_frames is None else settings.period_frames,
            )
        out[name] = settings
    return out


def _overlap_px(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.count_nonzero(a & b))


def _order(masks: MaskSet, inside: dict[str, np.ndarray], settings: dict[str, ObjectSettings], options) -> list[str]:
    """The objects nearest first: ``--order``, else the source's, else grounds behind the rest,
    where an overlap between two objects that nothing orders is an error."""
    names = list(masks.names)
    if options.order is not None:
        given = list(options.order)
        check_names(dict.fromkeys(given), names, "--order")
        twice = sorted({n for n in given if given.count(n) > 1})
        if twice:
            raise UsageError(f"--order names {twice[0]!r} twice")
        missing = [n for n in names if n not in given]
        if missing:
            raise UsageError(f"--order must name every object, nearest first; it leaves out {', '.join(missing)}")
        return given
    if masks.ordered:
        return names
    grounds = [n for n in names if settings[n].shape == Shape.GROUND]
    others = [n for n in names if n not in grounds]
    for group in (others, grounds):
        for i, a in enumerate(group):
            for b in group[i + 1 :]:
                count = _overlap_px(inside[a], inside[b])
                if count:
                    raise InputError(
                        f"the masks of {a!r} and {b!r} overlap ({count} pixels) and nothing says which is nearer: "
                        f"give the depth order, nearest first, e.g. --order {','.join([a, b] + [n for n in names if n not in (a, b)])}",
                        path=masks.path,
                    )
    return others + grounds


def grow(region: np.ndarray, px: int = 1) -> np.ndarray:
    """``region`` grown by ``px`` pixels (8-connected), computed over its box alone."""
    y0, y1, x0, x1 = bounding_box(region, pad=px)
    out = np.zeros_like(region)
    out[y0:y1, x0:x1] = ndimage.binary_dilation(region[y0:y1, x0:x1], structure=np.ones((3, 3), bool), iterations=px)
    return out


def _touching(added: np.ndarray, region: np.ndarray) -> np.ndarray:
    """The connected parts of ``added`` that touch ``region``."""
    out = np.zeros_like(added)
    if not added.any():
        return out
    y0, y1, x0, x1 = bounding_box(added, pad=1)
    labels, count = ndimage.label(added[y0:y1, x0:x1], structure=np.ones((3, 3), bool))
    touching = np.unique(labels[grow(region)[y0:y1, x0:x1] & added[y0:y1, x0:x1]])
    out[y0:y1, x0:x1] = np.isin(labels, touching[touching > 0])
    return out


def _complete(order: list[str], values: dict[str, np.ndarray], settings, completion: Completion):
    """Each object's region and contour values after the depth order: a farther ground loses what
    a nearer ground covers (grounds are coplanar), and with ``hull`` every object gains the hidden
    pixels of nearer objects inside its convex hull that touch it."""
    inside = {n: values[n] > INSIDE for n in order}
    regions: dict[str, np.ndarray] = {}
    contour_values: dict[str, np.ndarray] = {}
    nearer_objects = np.zeros(next(iter(inside.values())).shape, bool)
    nearer_grounds = np.zeros_like(nearer_objects)
    for name in order:
        region = inside[name].copy()
        v = values[name]
        ground = settings[name].shape == Shape.GROUND
        if ground and nearer_grounds.any():
            region &= ~nearer_grounds
            v = np.where(nearer_grounds, 0.0, v).astype(np.float32)
        if completion == Completion.hull and nearer_objects.any() and region.any():
            y0, y1, x0, x1 = bounding_box(region, pad=0)
            hull = np.zeros_like(region)
            hull[y0:y1, x0:x1] = convex_hull_image(region[y0:y1, x0:x1])
            added = _touching(hull & nearer_objects & ~region, region)
            if added.any():
                region |= added
                v = np.where(added, 1.0, v).astype(np.float32)
        regions[name] = region
        contour_values[name] = v
        (nearer_grounds if ground else nearer_objects)[...] |= inside[name]
    return regions, contour_values


def _check_camera(options: ProxyOptions) -> None:
    if not 0 < options.fov_deg < 180:
        raise UsageError(f"--fov-deg must be in (0, 180), not {options.fov_deg:g}")
    if not -90 < options.tilt_deg < 90:
        raise UsageError(f"--camera-tilt-deg must be in (-90, 90), not {options.tilt_deg:g}")
    if options.cell_px < 1:
        raise UsageError(f"--cell-px must be at least 1, not {options.cell_px}")


def _check_ground(name: str, top_y: float, camera: Camera, path: str) -> None:
    """A ground is seen only below the horizon; its top must be a pixel below it."""
    horizon = camera.horizon_y
    if top_y >= horizon + 1.0:
        return
    if camera.orthographic:
        raise InputError(
            f"{name!r} is a ground, and an orthographic camera tilted {camera.tilt_deg:g} degrees sees no horizontal "
            "plane: tilt it down (--camera-tilt-deg > 0)",
            path=path,
        )
    need = camera.tilt_for_horizon_above(top_y - 1.0)
    raise InputError(
        f"{name!r} is a ground, but its mask reaches row {top_y:.1f} and the camera's horizon is at row {horizon:.1f}: "
        f"a ground is seen only below the horizon; tilt the camera down at least {need:.2f} degrees "
        f"(--camera-tilt-deg, now {camera.tilt_deg:g}), widen --fov-deg, or make it another shape",
        path=path,
    )


def _lowest_row(region: np.ndarray) -> int:
    return int(np.flatnonzero(region.any(axis=1))[-1])


def _stands_on(region: np.ndarray, grounds: list[np.ndarray]) -> bool:
    """Whether the object's lowest pixels come within STAND_PX of a ground."""
    if not grounds:
        return False
    bottom = _lowest_row(region)
    feet = np.zeros_like(region)
    feet[max(bottom - 1, 0) : bottom + 1] = region[max(bottom - 1, 0) : bottom + 1]
    near = grow(feet, STAND_PX)
    return any((near & g).any() for g in grounds)


def _vertex_heights(mesh, heights: np.ndarray, box: tuple[int, int, int, int]) -> np.ndarray:
    """Heights (pixels) at the mesh's vertices: bilinear between pixel centres, 0 on the outline."""
    y0, _, x0, _ = box
    coords = [mesh.points[:, 1] - 0.5 - y0, mesh.points[:, 0] - 0.5 - x0]
    out = ndimage.map_coordinates(heights.astype(np.float64), coords, order=1, mode="constant", cval=0.0)
    out[mesh.on_outline] = 0.0
    return out


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit vertex normals: the sum of the faces' normals around each vertex, weighted by area."""
    tri = vertices[faces]
    face = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    corners = faces.ravel()
    out = np.stack([np.bincount(corners, np.repeat(face[:, k], 3), minlength=len(vertices)) for k in range(3)], axis=1)
    return out / np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-300)


def _orient(vertices: np.ndarray, faces: np.ndarray, camera: Camera) -> np.ndarray:
    """Faces wound so their normals face the camera (the 2D triangulation winds them one way)."""
    if not len(faces):
        return faces
    tri = vertices[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    centres = tri.mean(axis=1)
    towards = -camera.basis()[2][None, :] if camera.orthographic else np.array([0.0, camera.height_m, 0.0]) - centres
    facing = np.einsum("ij,ij->i", normals, towards)
    return faces[:, ::-1].copy() if np.sum(facing) < 0 else faces


def _box_zeros(box: tuple[int, int, int, int]) -> np.ndarray:
    return np.zeros((box[1] - box[0], box[3] - box[2]), np.float32)


def build_proxy(masks_path: str | os.PathLike, options: ProxyOptions | None = None) -> Proxy:
    """Read the masks and build one registered bas-relief mesh per object (see docs/proxy.md)."""
    path = os.fspath(masks_path)
    options = options or ProxyOptions()
    _check_camera(options)
    masks = read_masks(path, options)
    settings = _resolve_settings(masks, options)
    values = dict(zip(masks.names, masks.masks))
    inside = {n: v > INSIDE for n, v in values.items()}
    order = _order(masks, inside, settings, options)
    height, width = masks.shape
    camera = Camera(width, height, options.fov_deg, options.tilt_deg, options.orthographic)
    notes = list(masks.notes)
    for i, a in enumerate(order):
        for b in order[i + 1 :]:
            count = _overlap_px(inside[a], inside[b])
            if count:
                hidden = " (its hidden part completed behind it)" if options.completion == Completion.hull else ""
                notes.append(f"{a!r} and {b!r} overlap ({count} pixels): {a!r} is nearer, {b!r} behind it{hidden}")
    regions, contour_values = _complete(order, values, settings, options.completion)

    polygons = {}
    layers: list[depth_order.Layer] = []
    ground_regions = [regions[n] for n in order if settings[n].shape == Shape.GROUND]
    for name in order:
        shape = settings[name].shape
        polygon = outline_polygon(contour_values[name])
        if polygon.is_empty:
            raise InputError(f"mask {name!r} has no region larger than a pixel", path=path)
        polygons[name] = polygon
        region = regions[name]
        box = bounding_box(region, pad=1)
        grown = grow(region)
        if shape == Shape.GROUND:
            _check_ground(name, polygon.bounds[1], camera, path)
            layers.append(depth_order.Layer(name, True, region, grown, None, box))
            continue
        heights = None
        if shape == Shape.INFLATE:
            y0, y1, x0, x1 = box
            crop = region[y0:y1, x0:x1]
            relief = settings[name].relief_px or half_width_px(crop)
            given = settings[name].round
            round_ = 1.0 if given is None else given
            if not camera.orthographic and relief >= 0.5 * camera.focal_px:
                raise UsageError(
                    f"--object {name}: relief_px {relief:g} reaches half way to the camera "
                    f"(its focal length is {camera.focal_px:.0f} px); give a smaller relief_px"
                )
            heights = inflate(crop, relief, round_)
            settings[name] = replace(settings[name], relief_px=float(relief), round=float(round_))
        layer = depth_order.Layer(name, False, region, grown, heights, box)
        if _stands_on(region, ground_regions):
            contact = camera.ground_depth(np.array([polygon.bounds[3]]))[0]
            if np.isfinite(contact):
                layer.wanted, layer.standing = float(contact), True
        layers.append(layer)
    depths, placement_notes = depth_order.place(layers, camera)
    notes += placement_notes

    objects = []
    for layer in layers:
        name = layer.name
        mesh = triangulate(polygons[name], layer.region, options.cell_px if layer.heights is not None else None)
        x, y = mesh.points[:, 0], mesh.points[:, 1]
        if layer.ground:
            z = camera.ground_depth(y)
            base_depth = None
        else:
            base_depth = depths[name]
            h = np.zeros(len(x)) if layer.heights is None else _vertex_heights(mesh, layer.heights, layer.box)
            z = base_depth - h * (camera.pixel_m if camera.orthographic else base_depth / camera.focal_px)
        vertices = camera.points(x, y, z)
        faces = _orient(vertices, mesh.faces, camera)
        normals = vertex_normals(vertices, faces)
        lowest = int(np.argmax(y))
        origin = vertices[lowest].copy()
        if layer.ground:
            origin = vertices.mean(axis=0) * np.array([1.0, 0.0, 1.0])
        objects.append(
            ProxyObject(
                name=name,
                settings=settings[name],
                vertices=vertices,
                faces=faces,
                normals=normals,
                image_points=mesh.points,
                origin=origin,
                region=layer.region,
                depth_m=base_depth,
                standing=layer.standing and math.isclose(depths.get(name, 0.0), layer.wanted),
                heights_px=_box_zeros(layer.box) if layer.heights is None else layer.heights,
                box=layer.box,
            )
        )
    if camera.orthographic:
        nearest = min(float(np.min(camera.project(o.vertices)[2])) for o in objects)
        camera = replace(camera, back_m=max(0.0, NEAREST_M - nearest))
    return Proxy(path, camera, tuple(objects), tuple(notes), options.fps)
