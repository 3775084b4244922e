"""The two actions of a request, describe and render, as the script and the add-on run them."""

from __future__ import annotations

import os
from typing import Any

from . import camera as cam
from . import describe as describing
from . import load, materials, passes, render, rig
from .errors import SceneError
from .protocol import Request


def run_describe(request: Request) -> dict[str, Any]:
    scene = load.open_scene(request.scene)
    result = describing.describe(scene, None if request.frames is None else list(request.frames))
    result["files"] = load.source_files(request.scene)
    return {"ok": True, **result}


def run_render(request: Request) -> dict[str, Any]:
    """Render every pass of ``request`` at every frame; the frames written, by pass."""
    scene = load.open_scene(request.scene)
    passes.check_objects(scene, request)
    frames = list(request.frames) if request.frames is not None else list(range(scene.frame_start, scene.frame_end + 1))
    if not frames:
        raise SceneError("no frames to render")
    size = cam.frame_size(scene, request.resolution)
    scene.frame_set(frames[0])
    camera = cam.find_camera(scene, request.camera)
    cam.view_params(camera, scene, size)  # a panoramic camera is refused before any work
    rig.add_rig(scene, request.light_rig, camera)  # before the W jobs: it is one of their lights
    render.configure(scene, request.render, size)
    frame_aspect = cam.aspect(scene, size)
    images = {
        spec.painting: materials.load_painting(spec.painting, request.paintings[spec.painting], frame_aspect)
        for spec in request.passes
        if spec.kind == "painting" and spec.painting is not None
    }
    sticky = passes.write_rest_positions(scene, request, size) if request.projection.mode == "sticky" else None
    weights = [spec for spec in request.passes if spec.kind == "weight"]
    # the W jobs render first, with the scene's lights and world as they are: a T pass hides the
    # lights, and Blender 3.4 does not see a light inside a collection instance shown again
    jobs = (passes.weight_jobs(scene, request, weights, size) if weights else []) + [
        passes.painting_job(scene, request, spec, images[spec.painting], size, sticky)
        for spec in request.passes
        if spec.kind == "painting" and spec.painting is not None
    ]
    assert request.output_dir is not None
    try:
        os.makedirs(request.output_dir, exist_ok=True)
    except OSError as exc:
        raise SceneError(f"cannot make the output folder: {exc.strerror}", path=request.output_dir) from None
    written: dict[str, list[int]] = {}
    for job in jobs:
        own = [f for f in frames if f in job.frames] if job.frames is not None else frames
        if job.frames is not None and len(own) != len(set(job.frames)):
            raise SceneError(f"pass {job.passes[0].name}: its frames are not all among the frames rendered ({frames})")
        render.render_job(
            scene,
            job,
            own,
            request.output_dir,
            written,
            samples=request.render.samples,
            camera=camera if request.camera else None,
        )
    return {"ok": True, "blender": describing.compat.VERSION_STRING, "written": written}


def run(request: Request) -> dict[str, Any]:
    return run_describe(request) if request.action == "describe" else run_render(request)
