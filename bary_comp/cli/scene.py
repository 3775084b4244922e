"""``bary-comp scene``: T0, T1 and W rendered from a proxy scene on Blender, then (``-o``)
composited; and ``bary-comp blender-addon``, the same scene stage as a Blender add-on.

The composite takes the render command's options (``-w``, ``--preset``, ``--weights``, the
output's encoding, ``--overwrite`` ...), so ``bary-comp scene ... -o out.mp4 -w ...`` is the
passes and ``bary-comp render DIR/shot.toml -o out.mp4 -w ...`` in one. The commands are made
from the render command's parameters (:func:`scene_app`), which bary_comp/cli/app.py owns.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import typer

from bary_comp.cli.options import (
    ADDON,
    APP_SETTINGS,
    PROXY_SHAPE,
    SCENE,
    SCENE_ARG,
    SCENE_OUTPUT,
    Namespace,
    Param,
    build_chain,
    command,
    fail,
    render_options,
)
from bary_comp.cli.running import Cancel, PassProgress, composite, install_signals, restore_signals

#: The render command's parameters the scene command takes: those of the composite, its output
#: and the run. Left out: the inputs and their forms (the passes are the inputs), the output
#: (optional here: SCENE_OUTPUT), the per-input layers and colour spaces (the passes are
#: scene-linear EXR) and what only a render of existing files needs (--missing, video inputs).
COMPOSITE = (
    "frames",
    "light_filter",
    "weights",
    "ocio",
    "blend_space",
    "working_space",
    "clamp_w",
    "display",
    "view",
    "w_filter",
    "chain",
    "save_chain",
    "preset",
    "save_recipe",
    "exr_type",
    "exr_compression",
    "bit_depth",
    "png_compression",
    "jpeg_quality",
    "fps",
    "crf",
    "codec",
    "encoder_preset",
    "encoder_threads",
    "encoder_lookahead_frames",
    "jobs",
    "scheduler",
    "use_dask",
    "overwrite",
    "skip_existing",
    "max_pixels",
    "quiet",
    "json_summary",
    "list_filters",
)

EPILOG = """\
Examples:

\b
  bary-comp scene --setup
  bary-comp scene lily.blend --t0-painting shadow.png --t1-painting lit.png --passes shot/
  bary-comp render shot/shot.toml -o lily.mp4 -w "blur=sigma_px=2"
  bary-comp scene lily.blend --t0-painting shadow.png --t1-painting lit.png -o lily.mp4 --w-samples 64
  bary-comp scene lily.glb --t0-painting s.png --t1-painting l.png --object water:reflection=0.6:ior=1.33 -o c.####.exr
  bary-comp scene lily.blend --t0-painting s.png --t1-painting l.png --lights separate --light-painting key=lit_key.png --passes shot/
  bary-comp scene lily-scene.toml --frames 1-24 --resume -q
  bary-comp scene layers.psd --t0-painting s.png --t1-painting l.png --object water:shape=ground:reflection=0.6 -o c.mp4

\b
SCENE may also be masks, as bary-comp proxy takes them (a folder of masks, a layered PSD, a label
image with --labels): the proxy is built (--order, --camera-tilt-deg ...), written into the passes
folder (else the cache) and rendered, with the --light-rig sun by default. SCENE may be a recipe
(.toml) with a [scene] table, [objects.NAME] tables and the composite's
[render] and [output] tables (see README.md); options given here override it.

\b
Each pass's frames are kept in a cache keyed by what they depend on: a look change (-w, --preset,
the output) renders nothing, a light change renders only W. Blender: --blender-python, --blender,
else the environment --setup makes, else blender on PATH. Exit status: 0 done, 2 bad input or no
Blender, 1 Blender failed or died (the frames it finished are kept), 130/143 stopped by a signal.
"""


def scene_params(render_params: Sequence[Param]) -> tuple[Param, ...]:
    by_name = {p.name: p for p in render_params}
    return (SCENE_ARG, SCENE_OUTPUT, *SCENE, *PROXY_SHAPE, *(by_name[name] for name in COMPOSITE))


def _with_context(params: Sequence[Param], body) -> Any:
    """``command(params)`` with the click context first: the scene command asks which options
    the command line gave (they override a scene recipe's)."""
    import inspect

    from bary_comp.pipeline.malloc import keep_freed_memory

    def run(ctx: typer.Context, **values: Any) -> None:
        keep_freed_memory()
        body(ctx, Namespace(**values))

    context = inspect.Parameter("ctx", inspect.Parameter.KEYWORD_ONLY, annotation=typer.Context)
    run.__signature__ = inspect.Signature([context, *(p.parameter() for p in params)])  # type: ignore[attr-defined]
    run.__doc__ = body.__doc__
    run.__name__ = body.__name__
    return run


def _given(ctx: typer.Context, name: str) -> bool:
    """Whether the command line (or its environment) gave parameter ``name``."""
    source = ctx.get_parameter_source(name)
    return source is not None and source.name in ("COMMANDLINE", "ENVIRONMENT")


def _resolution(text: str | None) -> tuple[int, int] | None:
    from bary_comp.errors import UsageError

    if text is None:
        return None
    width, x, height = text.lower().partition("x")
    if not x or not width.strip().isdigit() or not height.strip().isdigit() or int(width) < 1 or int(height) < 1:
        raise UsageError(f"--resolution: give WIDTHxHEIGHT in pixels, e.g. 1280x720, not {text!r}")
    return (int(width), int(height))


def _light_paintings(texts: Sequence[str] | None) -> tuple[tuple[str, str], ...]:
    from bary_comp.errors import UsageError

    out = []
    for text in texts or ():
        light, eq, path = text.partition("=")
        if not eq or not light or not path:
            raise UsageError(f"--light-painting {text}: give LIGHT=FILE, e.g. key=lit_key.png")
        out.append((light, os.path.abspath(path)))
    return tuple(out)


def _setup(args: Namespace) -> None:
    from bary_comp.errors import BaryCompError
    from bary_comp.scene.setup import setup

    def report(line: str) -> None:
        if not args.quiet:
            typer.echo(f"bary-comp scene --setup: {line}", err=True)

    try:
        setup(args.pip_option or (), report=report)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)


def _merged(ctx: typer.Context, args: Namespace, params: Sequence[Param]):
    """The scene's options, objects, composite options and output: the command line over the
    recipe (when SCENE is one) over the defaults."""
    import dataclasses

    from bary_comp.objects import parse_object_options
    from bary_comp.pipeline.options import RenderOptions
    from bary_comp.recipe.scene import is_scene_recipe, load_scene_recipe
    from bary_comp.recipe.scene_model import SceneOptions, SceneRecipe

    recipe: SceneRecipe | None = None
    scene = args.scene
    if scene is not None and scene.lower().endswith(".toml"):
        if not is_scene_recipe(scene):
            from bary_comp.errors import UsageError

            raise UsageError("not a scene recipe (a TOML file with a [scene] table)", path=scene)
        recipe = load_scene_recipe(scene)
    base = recipe.scene if recipe is not None else SceneOptions(scene=os.path.abspath(scene) if scene else "")
    fields: dict[str, Any] = {}
    for p in params:
        if p.scene and (recipe is None or _given(ctx, p.name)):
            value = getattr(args, p.name)
            fields[p.name] = os.path.abspath(value) if p.name in ("t0_painting", "t1_painting") and value else value
    if recipe is None or _given(ctx, "resolution"):
        fields["resolution"] = _resolution(args.resolution)
    if recipe is None or _given(ctx, "light_painting"):
        fields["light_paintings"] = _light_paintings(args.light_painting)
    options = dataclasses.replace(base, **fields)
    chain_given = any(_given(ctx, n) for n in ("w_filter", "chain", "preset"))
    chain = build_chain(args.w_filter, args.chain, args.preset) if recipe is None or chain_given else None
    render = render_options(params, args, chain=chain)
    if recipe is not None:
        kept = {p.name: getattr(recipe.options, p.name) for p in params if p.setting and not _given(ctx, p.name)}
        render = dataclasses.replace(render, **kept, chain=chain if chain_given else recipe.options.chain)
    output = args.output if args.output is not None or recipe is None else recipe.output
    objects = parse_object_options(args.object or [])
    assert isinstance(render, RenderOptions)
    return options, (recipe.objects if recipe is not None else {}), objects, render, output, scene


def _check_output(output: str, frames: Sequence[int], render, inputs: Sequence[str]) -> None:
    """Before Blender starts: an output the composite could not write."""
    from bary_comp.io.formats import is_video_name
    from bary_comp.io.output_safety import check_outputs
    from bary_comp.io.sequence import output_pattern

    pattern = None if is_video_name(output) else output_pattern(output, frames)
    paths = [output] if pattern is None else [pattern.path(f) for f in frames]
    check_outputs(
        paths,
        inputs,
        (),
        replace=render.overwrite or render.skip_existing,
        example="c.####.exr",
        keep_option=pattern is not None,
    )


def _light_chains(texts: Sequence[str] | None) -> dict[str, Any]:
    from bary_comp import filters
    from bary_comp.errors import UsageError

    chains: dict[str, Any] = {}
    for text in texts or ():
        name, eq, chain = text.partition("=")
        if not eq:
            raise UsageError(f"--light-filter {text}: give NAME=CHAIN, e.g. key=hue=shift_deg=20")
        try:
            found = filters.parse(chain)
        except filters.FilterError as exc:
            raise UsageError(f"--light-filter {text}: {exc}") from None
        chains[name] = chains[name] + found if name in chains else found
    return chains


def _run(ctx: typer.Context, args: Namespace, params: Sequence[Param]) -> None:
    from bary_comp.errors import UsageError
    from bary_comp.io.sequence import parse_frames
    from bary_comp.recipe.scene import save_scene_recipe
    from bary_comp.recipe.scene_model import SceneRecipe
    from bary_comp.scene.blender import find_blender, stop_all
    from bary_comp.scene.cache import Cache
    from bary_comp.scene.passes_dir import PassesDir
    from bary_comp.scene.request import plan_job, read_painting
    from bary_comp.scene.shot import shot_inputs, shot_options, write_shot
    from bary_comp.scene.stage import check_scene_file, run_stage

    options, recipe_objects, cli_objects, render, output, source = _merged(ctx, args, params)
    options = _from_masks(options, args, cli_objects)
    check_scene_file(options.scene)
    if options.t0_painting is None or options.t1_painting is None:
        raise UsageError(
            "give both paintings: --t0-painting FILE (the shadow painting) and --t1-painting FILE (the lit one)"
        )
    paintings = {
        "T0": read_painting("T0", options.t0_painting, options.t0_painting_colorspace, "--t0-painting-colorspace"),
        "T1": read_painting("T1", options.t1_painting, options.t1_painting_colorspace, "--t1-painting-colorspace"),
    }
    light_paintings = {
        light: read_painting(f"T1_{light}", path, None, "--light-painting") for light, path in options.light_paintings
    }
    light_chains = _light_chains(args.light_filter)
    frames = parse_frames(render.frames) if isinstance(render.frames, str) else render.frames
    if frames is not None:
        frames = tuple(frames)
    if args.save_recipe is not None:
        save_scene_recipe(
            SceneRecipe(options, {**recipe_objects, **_merge_objects(recipe_objects, cli_objects)}, render, output),
            args.save_recipe,
        )
    if args.save_chain is not None and render.chain is not None:
        from bary_comp import filters

        try:
            filters.save_chain(render.chain, args.save_chain)
        except OSError as exc:
            fail(f"--save-chain: cannot write {args.save_chain} ({exc.strerror})", 1)
    blender = find_blender(blender=args.blender, blender_python=args.blender_python)
    cache = Cache(options.cache)
    cancel = Cancel()
    previous = install_signals(
        cancel, stop_all, first_message="bary-comp: stopping Blender; the frames it finished are kept"
    )
    progress = PassProgress(quiet=args.quiet, terminal=sys.stderr.isatty())
    try:
        described = time.perf_counter()
        description = _describe(blender, cache, options, frames, cancel)
        described = time.perf_counter() - described
        job = plan_job(
            options,
            description,
            paintings=paintings,
            light_paintings=light_paintings,
            recipe_objects=recipe_objects,
            cli_objects=cli_objects,
            frames=frames,
            recipe=source if source.lower().endswith(".toml") else None,
        )
        _check_light_filters(light_chains, job)
        if output is not None:
            inputs = [options.scene, *(p.path for p in job.paintings.values())]
            _check_output(output, job.frames, render, inputs)
        if options.passes is not None:
            folder = PassesDir(options.passes)
        else:
            identity = {"scene": options.scene, "options": repr(options), "objects": repr(job.objects)}
            folder = PassesDir(cache.shot_folder(Path(options.scene).stem, identity))
        summary = run_stage(
            job,
            blender,
            cache,
            folder,
            resume=render.skip_existing,
            overwrite=render.overwrite or options.passes is None,
            progress=progress,
            cancel=cancel,
            renderer=_dask_renderer(args, render, blender, cache, progress, cancel),
        )
    finally:
        progress.stop()
        restore_signals(previous)
    summary.describe_seconds = described
    summary.shot = write_shot(job, folder, render, output, light_chains)
    if not args.quiet:
        typer.echo(summary.line(), err=True)
        typer.echo(f"bary-comp scene: wrote {summary.shot} (bary-comp render {summary.shot} -o OUTPUT)", err=True)
    report: dict[str, Any] = {"scene": summary.to_dict()}
    if output is not None:
        import dataclasses

        from bary_comp.pipeline.plan import make_plan_for

        opts = dataclasses.replace(
            shot_options(job, render),
            frames=job.frames,
            overwrite=render.overwrite,
            skip_existing=render.skip_existing,
            jobs=render.jobs,
        )
        inputs_ = shot_inputs(job, folder, opts, light_chains)
        plan = make_plan_for(inputs_, output, opts)
        result = composite(plan, inputs_, quiet=args.quiet, scheduler=args.scheduler, use_dask=args.use_dask)
        report["composite"] = result.to_dict()
        if not args.quiet:
            typer.echo(result.line(), err=True)
    if args.json_summary:
        import json

        typer.echo(json.dumps(report, indent=2))


def _from_masks(options, args: Namespace, objects):
    """``options`` unchanged, or, when SCENE is masks (a folder, a PSD, a label image with
    --labels), with the proxy built from them as its scene (bary_comp/scene/from_masks.py)."""
    from bary_comp.scene.from_masks import is_masks, proxy_scene

    if not is_masks(options.scene, None if args.labels is None else str(args.labels)):
        return options
    from bary_comp.cli.proxy import proxy_options

    proxy = proxy_options(args, fps=args.fps or 24.0)
    return proxy_scene(options, proxy, objects)


def _check_light_filters(chains, job) -> None:
    """``--light-filter`` names lights of ``--lights separate`` (by their pass names)."""
    from bary_comp.errors import UsageError

    if not chains:
        return
    lights = [p.light for p in job.passes if p.kind == "weight" and p.light is not None]
    if not lights:
        raise UsageError("--light-filter gives a light its own W chain: it needs --lights separate")
    for name in chains:
        if name not in lights:
            raise UsageError(f"--light-filter: no light named {name!r}; the lights are {', '.join(lights)}")


def _merge_objects(recipe_objects, cli_objects):
    """The recipe's objects with the command line's keys over them (for --save-recipe)."""
    from bary_comp.objects import ObjectSettings

    return {name: recipe_objects.get(name, ObjectSettings()).merged(s) for name, s in cli_objects.items()}


def _describe(blender, cache, options, frames, cancel):
    """The scene's description of ``frames`` (None: the scene's range) and of the frame a sticky
    projection projects from."""
    from bary_comp.scene.stage import describe_scene
    from bary_comp.settings import Projection

    sticky = options.projection_frame if options.projection == Projection.sticky else None
    asked = None if frames is None else sorted({*frames, *(() if sticky is None else (sticky,))})
    description = describe_scene(blender, cache, options, asked, cancel=cancel)
    if sticky is not None and sticky not in description.geometry:  # outside the scene's range
        description = describe_scene(blender, cache, options, [*description.frame_range, sticky], cancel=cancel)
    return description


def _dask_renderer(args: Namespace, render, blender, cache, progress, cancel):
    """The Dask renderer when --scheduler or --dask asks for one, else None (render here)."""
    address = args.scheduler or (os.environ.get("DASK_SCHEDULER_ADDRESS") if args.use_dask else None)
    if not (address or args.use_dask):
        return None
    from bary_comp.scene.distributed import dask_renderer

    return dask_renderer(blender, cache, scheduler=address, workers=render.workers, progress=progress, cancel=cancel)


def scene_app(render_params: Sequence[Param]) -> typer.Typer:
    """The ``scene`` and ``blender-addon`` commands, ``scene`` taking the render command's
    composite parameters (``render_params``: bary_comp/cli/app.py's RENDER)."""
    params = scene_params(render_params)
    app = typer.Typer(**APP_SETTINGS)

    def scene_command(ctx: typer.Context, args: Namespace) -> None:
        """Render T0, T1 and W from a proxy scene on Blender (the paintings projected onto the
        proxies, mirrors and glass from each object's k_s, t and eta, W under the scene's lights)
        into a passes folder with its recipe, shot.toml; with -o, composite them too."""
        from bary_comp.errors import BaryCompError

        if args.setup:
            _setup(args)
            if args.scene is None:
                return
        if args.scene is None:
            fail("give SCENE (a .blend, .glb/.gltf, .obj, .fbx or USD file, or a scene recipe), or --setup", 2)
        try:
            _run(ctx, args, params)
        except BaryCompError as exc:
            fail(str(exc), exc.exit_code)

    app.command("scene", epilog=EPILOG)(_with_context(params, scene_command))

    @app.command("blender-addon")
    @command(ADDON)
    def addon_command(args: Namespace) -> None:
        """Write the scene stage as a Blender add-on (a zip: Edit > Preferences > Add-ons > Install):
        a panel in the 3D view for the paintings, each object's k_s, t, eta and colour, the passes,
        and the composite through bary-comp."""
        from bary_comp.errors import BaryCompError
        from bary_comp.scene.addon import write_addon

        try:
            count = write_addon(args.output, overwrite=args.overwrite)
        except BaryCompError as exc:
            fail(str(exc), exc.exit_code)
        typer.echo(f"bary-comp: wrote {args.output} ({count} files)", err=True)

    return app
