"""``DIR/shot.toml``: the recipe that composites a passes folder (``bary-comp render DIR/shot.toml
-o out.mp4``), and the same inputs for the composite ``bary-comp scene -o`` makes itself.

One light (``--lights combined``): ``T0``, ``T1``, ``W``. Several (``--lights separate``): the
several-lights form, C = T0 + sum_i W_i (T1_i - T0), a light per light object (its ``W_<light>``,
and its ``T1_<light>`` when it has a painting of its own, else ``T1``) and one for the world
(``W_world``) when it emits; the parts sum to W, so with one T1 this is the combined composite.
The recipe names no frames (it composites every frame in the folder) and the scene's frame rate.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

from bary_comp.filters import Chain
from bary_comp.pipeline.inputs import Inputs, Light, light_inputs, three_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe import Recipe, save_recipe
from bary_comp.recipe.model import normal_chain
from bary_comp.scene.passes_dir import PassesDir
from bary_comp.scene.request import SceneJob
from bary_comp.settings import SceneLights

SHOT = "shot.toml"
#: Settings of a run, not of the shot: left out of shot.toml.
_RUN_ONLY = ("frames", "overwrite", "skip_existing", "jobs")
#: The per-input fields a scene's passes never need (the passes are scene-linear EXR, RGB).
_PER_INPUT = ("t0_layer", "t1_layer", "w_layer", "t0_colorspace", "t1_colorspace", "w_colorspace")


def shot_options(job: SceneJob, options: RenderOptions) -> RenderOptions:
    """The composite's settings as the shot keeps them: the scene's fps unless one is given."""
    default = RenderOptions()
    kept = {name: getattr(default, name) for name in (*_RUN_ONLY, *_PER_INPUT)}
    fps = options.fps if options.fps is not None else job.description.fps
    return dataclasses.replace(options, **kept, fps=fps)


def shot_inputs(
    job: SceneJob,
    folder: PassesDir,
    options: RenderOptions,
    light_chains: Mapping[str, Chain] | None = None,
) -> Inputs:
    """The passes as the composite's inputs; ``light_chains``: a light's own W chain (by pass name part)."""

    def pattern(name: str) -> str:
        return str(folder.pattern(name))

    if job.options.lights != SceneLights.separate:
        return three_inputs(pattern("T0"), pattern("T1"), pattern("W"), options)
    names = {p.name for p in job.passes}
    lights = []
    for spec in job.passes:
        if spec.kind != "weight" or spec.light is None:
            continue
        painting = f"T1_{spec.light}" if f"T1_{spec.light}" in names else "T1"
        chain = (light_chains or {}).get(spec.light, normal_chain(options.chain))
        lights.append(Light(spec.light, pattern(painting), pattern(spec.name), chain=chain))
    return light_inputs(pattern("T0"), lights, options)


def write_shot(
    job: SceneJob,
    folder: PassesDir,
    options: RenderOptions,
    output: str | None = None,
    light_chains: Mapping[str, Chain] | None = None,
) -> Path:
    """Write ``folder/shot.toml`` (atomically); returns its path."""
    kept = shot_options(job, options)
    inputs = shot_inputs(job, folder, kept, light_chains)
    if job.options.lights == SceneLights.separate:
        kept = dataclasses.replace(kept, chain=None)  # each light carries its chain
    else:
        kept = dataclasses.replace(kept, chain=normal_chain(kept.chain))
    path = folder.root / SHOT
    folder.root.mkdir(parents=True, exist_ok=True)
    save_recipe(Recipe(inputs, kept, output), path)
    return path
