"""Rendering: the render settings, and each job's frames written to a temporary name and renamed.

Blender writes a render to its final path directly, so a killed render would leave a truncated
file under the name of a finished frame. Here the compositor's File Output nodes write
``<dir>/<pass>/.<pass>.<frame>.<pid>.tmp.exr`` and each file is renamed (``os.replace``, atomic)
to ``<dir>/<pass>/<pass>.<frame:04d>.exr`` once the render of its frame has returned; the
``frame`` event follows the rename.
"""

from __future__ import annotations

import os
import time
from typing import Any

import bpy

from . import compat
from .errors import SceneError
from .passes import Job
from .protocol import RenderSettings, emit


def configure(scene: Any, settings: RenderSettings, size: tuple[int, int]) -> None:
    """The render settings every pass shares (docs/scene-protocol.md, "Render settings")."""
    render = scene.render
    render.engine = compat.engine_id(settings.engine)
    render.resolution_x, render.resolution_y = size
    render.resolution_percentage = 100
    render.use_border = False
    render.use_crop_to_border = False
    render.filter_size = settings.pixel_filter_px  # EEVEE's filter
    render.threads_mode = "FIXED" if settings.threads else "AUTO"
    if settings.threads:
        render.threads = settings.threads
    compat.scene_linear_output(scene)
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.samples = settings.samples
    cycles.use_adaptive_sampling = False  # the same samples in every pixel and every pass
    compat.denoiser_off(scene)
    cycles.seed = settings.seed
    cycles.use_animated_seed = settings.animated_seed
    cycles.pixel_filter_type = "BLACKMAN_HARRIS"
    cycles.filter_width = settings.pixel_filter_px
    cycles.sample_clamp_direct = 0.0  # no clipping of bright paintings or lights
    cycles.sample_clamp_indirect = 0.0
    cycles.light_sampling_threshold = 0.0
    cycles.blur_glossy = 0.0  # a mirror stays a mirror
    cycles.caustics_reflective = settings.caustics
    cycles.caustics_refractive = settings.caustics
    if settings.light_bounces is not None:
        bounces = settings.light_bounces
        cycles.max_bounces = bounces
        cycles.diffuse_bounces = cycles.glossy_bounces = cycles.transmission_bounces = bounces
        cycles.transparent_max_bounces = max(bounces, cycles.transparent_max_bounces)
    if settings.engine == "eevee":
        compat.eevee_settings(scene, settings.samples)


def _compositor(scene: Any, job: Job, output_dir: str) -> dict[str, Any]:
    """The compositor for ``job``: a File Output node per pass, fed by the render or by the sum of
    its light groups. The File Output nodes by pass name."""
    tree = compat.compositor_tree(scene)
    layers = tree.nodes.new("CompositorNodeRLayers")
    layers.scene = scene
    layers.layer = scene.view_layers[0].name
    nodes = {}
    for spec in job.passes:
        folder = os.path.join(output_dir, spec.name)
        os.makedirs(folder, exist_ok=True)
        node = compat.file_output(tree, folder + os.sep, job.alpha)
        groups = job.sources[spec.name]
        if groups is None:
            socket = layers.outputs["Image"]
        else:
            sockets = [layers.outputs[compat.light_group_socket(g)] for g in groups]
            if not sockets:
                raise SceneError(f"pass {spec.name} names no light and not the world")
            socket = sockets[0]
            for other in sockets[1:]:
                socket = compat.add_images(tree, socket, other)
        tree.links.new(socket, node.inputs[0])
        nodes[spec.name] = node
    return nodes


def temp_name(name: str) -> str:
    """The File Output node's name for a frame not yet finished (its ``####`` is the frame)."""
    return f".{name}.####.{os.getpid()}.tmp"


def final_path(output_dir: str, name: str, frame: int) -> str:
    return os.path.join(output_dir, name, f"{name}.{frame:04d}.exr")


def _written_temp(folder: str, name: str) -> str:
    suffix = f".{os.getpid()}.tmp.exr"
    found = [f for f in os.listdir(folder) if f.startswith(f".{name}.") and f.endswith(suffix)]
    if len(found) != 1:
        raise RuntimeError(f"Blender wrote {len(found)} files for pass {name} in {folder}: {found}")
    return os.path.join(folder, found[0])


def render_job(
    scene: Any,
    job: Job,
    frames: list[int],
    output_dir: str,
    written: dict[str, list[int]],
    *,
    samples: int,
    camera: Any = None,
) -> None:
    """Render ``job`` at each frame through ``camera`` (None: the scene's, markers included), at
    its passes' own samples or ``samples``; every pass's file renamed into place, with its events."""
    layer = scene.view_layers[0]
    job.prepare(layer)
    samples = job.samples if job.samples is not None else samples
    scene.cycles.samples = samples
    scene.eevee.taa_render_samples = samples
    nodes = _compositor(scene, job, output_dir)
    for spec in job.passes:
        emit("pass", **{"pass": spec.name, "frames": len(frames)})
        written.setdefault(spec.name, [])
    for frame in frames:
        start = time.monotonic()
        scene.frame_set(frame)
        if camera is not None:
            scene.camera = camera  # over the timeline's camera markers
        for update in job.per_frame:
            update(frame)
        for name, node in nodes.items():
            compat.set_file_name(node, temp_name(name))
        result = bpy.ops.render.render(write_still=False, scene=scene.name, layer=layer.name)
        if "FINISHED" not in result:
            raise RuntimeError(f"Blender's render of frame {frame} returned {sorted(result)}")
        seconds = time.monotonic() - start
        for name in nodes:
            folder = os.path.join(output_dir, name)
            os.replace(_written_temp(folder, name), final_path(output_dir, name, frame))
            written[name].append(frame)
            emit("frame", **{"pass": name, "frame": frame, "seconds": round(seconds, 3)})
