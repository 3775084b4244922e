"""Pre-flight: everything a render needs, checked from file headers before frame one.

A plan resolves the three inputs, matches their frames, reads every header it will use (no
pixels), checks sizes, layers and colour spaces, and decides the output. Every problem found is
reported at once, so a bad frame 900 fails in the first second, not after 899 frames.
"""

from __future__ import annotations

import bisect
import os
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, fields

import filters
from compositor.colour.config import ColourConfig, load_config
from compositor.colour.convert import Conversion, conversion, matrix_note
from compositor.colour.spaces import SpaceChoice, choose_working_space, detect_input_space
from compositor.errors import BaryCompError, InputError, UsageError
from compositor.io.channels import Selection, base_name, select_channels
from compositor.io.probe import ImageProps, read_props
from compositor.io.sequence import Source, format_frames, parse_frames, resolve_source
from compositor.pipeline.input_plan import InputPlan
from compositor.pipeline.inputs import Role, three_inputs
from compositor.pipeline.options import ChainLike, RenderOptions
from compositor.pipeline.output import OutputPlan, plan_output
from compositor.pipeline.plan_video import map_video_frames, number_videos
from compositor.recipe.record import with_recipe
from compositor.settings import BlendSpace, Missing, one_of

_MAX_LISTED = 12


@dataclass(frozen=True)
class InputsPlan:
    """The inputs part of a plan: frames, each input's files, channels and colour, the working
    space and the W chain. What the tools that render nothing to disk (preview, tune) need."""

    frames: tuple[int, ...]  # frames to render, in order
    timeline: tuple[int, ...]  # every frame of the sequence (temporal windows stop at its ends)
    inputs: Mapping[str, InputPlan]
    width: int
    height: int
    working: SpaceChoice
    config: ColourConfig
    chain: filters.Chain
    options: RenderOptions
    notes: tuple[str, ...] = field(default=())
    origin: tuple[int, int] = (0, 0)  # the display window's top-left pixel, shared by the inputs
    colour_names: tuple[str, ...] = ("R", "G", "B")  # the output's colour channels (see output_colour_names)

    @property
    def channels(self) -> int:
        return max(p.colour_channels for p in self.inputs.values())

    @property
    def has_alpha(self) -> bool:
        return self.inputs["T0"].has_alpha or self.inputs["T1"].has_alpha


@dataclass(frozen=True)
class Plan(InputsPlan):
    """A whole render's plan: the inputs part and what is written (the output plan)."""

    output: OutputPlan = field(kw_only=True)


class Problems:
    """Collects pre-flight problems so that all of them are reported together."""

    def __init__(self) -> None:
        self.items: list[BaryCompError] = []

    def add(self, error: BaryCompError) -> None:
        self.items.append(error)

    def raise_if_any(self) -> None:
        if not self.items:
            return
        if len(self.items) == 1:
            error = self.items[0]
        else:
            lines = [str(e) for e in self.items[:_MAX_LISTED]]
            more = len(self.items) - _MAX_LISTED
            if more > 0:
                lines.append(f"... and {more} more problems")
            error = InputError(f"{len(self.items)} problems found before rendering:\n  " + "\n  ".join(lines))
        error.problems = list(self.items)  # each problem on its own, for inspect
        raise error


def as_chain(chain: ChainLike) -> filters.Chain:
    """A W chain given in any form (None, a filtergraph, a Chain, a sequence of filters) as a Chain."""
    if chain is None:
        return filters.Chain([])
    if isinstance(chain, str):
        try:
            return filters.parse(chain)
        except filters.FilterError as exc:
            raise UsageError(f"-w/--w-filter: {exc}") from None
    if isinstance(chain, filters.Chain):
        return chain
    return filters.Chain(list(chain))


def _timeline(sources: dict[str, Source], requested: tuple[int, ...] | None) -> tuple[int, ...]:
    """The frames of the image sequences (of the videos when there are none), and ``requested``."""
    frames: set[int] = set()
    sequences = [s for s in sources.values() if not s.is_still and not s.is_video]
    for src in sequences or [s for s in sources.values() if s.is_video]:
        frames.update(src.frames)
        if src.pattern is not None and src.pattern.declared:
            frames.update(src.pattern.declared)
    if not frames:
        return requested or (1,)
    if requested:
        frames.update(requested)
    return tuple(sorted(frames))


def _map_frames(src: Source, needed: tuple[int, ...], missing: str, problems: Problems) -> dict[int, int | None]:
    """Source frame for each needed frame, following the missing-frame policy inside the
    sequence; frames outside its range are an error whatever the policy."""
    have = sorted(src.frames)
    have_set = set(have)
    if not have:
        problems.add(InputError(f"{src.label}: no frames of {src.pattern} exist on disk", path=src.spec))
        return {}
    first, last = have[0], have[-1]
    mapping: dict[int, int | None] = {}
    outside, gaps = [], []
    for frame in needed:
        if frame in have_set:
            mapping[frame] = frame
            continue
        if frame < first or frame > last:
            outside.append(frame)
            continue
        if missing == "error":
            gaps.append(frame)
        elif missing == "hold":
            mapping[frame] = have[bisect.bisect_left(have, frame) - 1]
        else:
            mapping[frame] = None
    if outside:
        problems.add(
            InputError(
                f"{src.label} lacks frames {format_frames(outside)} (it has {format_frames(have)})",
                path=str(src.pattern),
            )
        )
    if gaps:
        problems.add(
            InputError(
                f"{src.label} is missing frames {format_frames(gaps)} inside its range "
                "(use --missing hold or --missing black to fill gaps)",
                path=str(src.pattern),
            )
        )
    return mapping


def _read_headers(paths: dict[int, str], max_pixels: int, problems: Problems) -> dict[int, ImageProps]:
    found: dict[int, ImageProps] = {}

    def one(item):
        frame, path = item
        try:
            return frame, read_props(path, max_pixels=max_pixels), None
        except BaryCompError as exc:
            return frame, None, exc

    workers = min(8, max(1, len(paths)))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for frame, props, error in pool.map(one, sorted(paths.items())):
            if error is not None:
                error.frame = frame if frame else None
                problems.add(error)
            else:
                found[frame] = props
    return found


def make_plan(t0: str, t1: str, w: str, output: str, options: RenderOptions = RenderOptions()) -> Plan:
    """Check everything a render needs from headers alone; raise InputError/UsageError (exit 2)."""
    inputs = plan_inputs(t0, t1, w, options)
    input_paths = _input_files(inputs.inputs)
    directory_inputs = [os.path.realpath(s) for s in (t0, t1, w) if os.path.isdir(s)]
    out = plan_output(
        output,
        inputs.frames,
        inputs.width,
        inputs.height,
        inputs.inputs,
        inputs.working,
        inputs.config,
        inputs.options,
        input_paths,
        directory_inputs,
        origin=inputs.origin,
    )
    out = with_recipe(out, three_inputs(t0, t1, w, options), options)
    note = matrix_note(out.from_working) if isinstance(out.from_working, Conversion) else None
    notes = inputs.notes + ((f"the working space to the output: {note}",) if note else ())
    parts = {f.name: getattr(inputs, f.name) for f in fields(InputsPlan)}
    return Plan(**{**parts, "notes": notes}, output=out)


def plan_inputs(t0: str, t1: str, w: str, options: RenderOptions = RenderOptions()) -> InputsPlan:
    """The inputs part of the pre-flight: every input resolved, mapped and its headers checked."""
    opts = options
    if opts.missing not in set(Missing):
        raise UsageError(f"--missing must be {one_of(Missing)}, got {opts.missing!r}")
    if opts.blend_space not in set(BlendSpace):
        raise UsageError(f"--blend-space must be {one_of(BlendSpace)}, got {opts.blend_space!r}")
    specs = three_inputs(t0, t1, w, opts)
    chain = as_chain(specs.weights[0].chain)
    requested = None
    if opts.frames is not None:
        requested = parse_frames(opts.frames) if isinstance(opts.frames, str) else tuple(sorted(set(opts.frames)))
    problems = Problems()
    sources: dict[str, Source] = {}
    for spec in specs:
        try:
            sources[spec.label] = resolve_source(spec.label, spec.path)
        except BaryCompError as exc:
            problems.add(exc)
    problems.raise_if_any()
    video_props = number_videos(sources, opts, problems)
    problems.raise_if_any()

    timeline = _timeline(sources, None)
    frames = requested or timeline
    if requested:
        timeline = _timeline(sources, requested)
    # W may need neighbours of the rendered frames for temporal filters.
    radius = chain.radius_frames
    w_needed = frames
    if radius:
        index = {f: i for i, f in enumerate(timeline)}
        wanted: set[int] = set()
        for f in frames:
            i = index[f]
            wanted.update(timeline[max(0, i - radius) : i + radius + 1])
        w_needed = tuple(sorted(wanted))

    cfg = load_config(opts.ocio)
    plans: dict[str, dict] = {}
    for label, src in sources.items():
        weight = specs[label].role is Role.weight
        needed = w_needed if weight else frames
        if not weight and w_needed is not frames and not src.is_still:
            # Filters before a temporal one run on W's neighbour frames too, and may read those
            # frames' T0/T1 as guides (regions, guided blur, flow_guide=t1): map the neighbour
            # frames the input has (a gap there is no error: a chain may never read it).
            have = set(src.frames)
            needed = tuple(sorted(set(frames) | {f for f in w_needed if f in have}))
        if src.is_still:
            frame_map: dict[int, int | None] = {}
            paths = {0: src.path(0)}
        elif src.is_video:
            frame_map = map_video_frames(src, needed, opts.missing, problems)
            paths = {}
        else:
            frame_map = _map_frames(src, needed, opts.missing, problems)
            paths = {sf: src.path(sf) for sf in set(frame_map.values()) if sf is not None}
        if src.is_video:  # one header (read by number_videos) for every frame
            headers: dict[int, ImageProps] = {
                sf: video_props[label] for sf in set(frame_map.values()) if sf is not None
            }
        else:
            headers = _read_headers(paths, opts.max_pixels, problems)
        plans[label] = {"source": src, "frame_map": frame_map, "props": headers}
    problems.raise_if_any()

    # Sizes, channels and colour.
    sizes: dict[tuple[int, int, int, int], dict[str, None]] = {}  # window -> inputs' files (in order, once each)
    inputs: dict[str, InputPlan] = {}
    spaces: dict[str, SpaceChoice] = {}
    for label, info in plans.items():
        selections: dict[int, Selection] = {}
        layouts: dict[tuple[int, bool], int] = {}
        tags: dict[tuple, int] = {}
        for sf, props in sorted(info["props"].items()):
            try:
                sel = select_channels(props, specs[label].layer, label=label)
            except BaryCompError as exc:
                exc.frame = sf or None
                problems.add(exc)
                continue
            selections[sf] = sel
            layouts.setdefault((len(sel.colour), sel.alpha is not None), sf)
            tags.setdefault((props.colorspace, props.chromaticities), sf)
            window = props.parts[sel.part].display_window
            sizes.setdefault(window, {})[f"{label} {props.path}"] = None
        if len(layouts) > 1:
            described = ", ".join(
                f"{c} colour channel(s){' + alpha' if a else ''} from frame {f}" for (c, a), f in layouts.items()
            )
            problems.add(InputError(f"{label}: frames differ in channel layout: {described}", path=info["source"].spec))
        if len(tags) > 1 and not specs[label].colorspace:
            described = ", ".join(f"{cs or chroma or 'none'} from frame {f}" for (cs, chroma), f in tags.items())
            problems.add(
                InputError(
                    f"{label}: frames disagree on their colour space ({described}); set {specs[label].colorspace_option}",
                    path=info["source"].spec,
                )
            )
        first_props = next(iter(sorted(info["props"].items())), (None, None))[1]
        if first_props is None or not selections:
            continue
        try:
            spaces[label] = detect_input_space(
                first_props, cfg, specs[label].colorspace, specs[label].colorspace_option
            )
        except BaryCompError as exc:
            problems.add(exc)
            continue
        (channels, alpha) = next(iter(layouts))
        info.update(selections=selections, channels=channels, alpha=alpha)
    if len(sizes) > 1:
        described = "; ".join(
            f"{_window_text(window)}: {', '.join(list(names)[:2])}{' ...' if len(names) > 2 else ''}"
            for window, names in sizes.items()
        )
        problems.add(InputError(f"inputs differ in resolution (display window): {described}"))
    problems.raise_if_any()

    working = choose_working_space(spaces, cfg, opts.blend_space, opts.working_space)
    for label, info in plans.items():
        inputs[label] = InputPlan(
            label=label,
            source=info["source"],
            frame_map=info["frame_map"],
            props=info["props"],
            selection=info["selections"],
            space=spaces[label],
            to_working=conversion(cfg, spaces[label].name, working.name),
            colour_channels=info["channels"],
            has_alpha=info["alpha"],
        )
    x, y, width, height = next(iter(sizes))

    for filt in chain:
        try:
            filt.preflight(width, height)
        except filters.FilterError as exc:
            raise UsageError(f"-w/--w-filter: {exc}") from None
    notes = []
    if inputs["W"].has_alpha:
        notes.append("W's alpha is ignored: its colour channels are the weights")
    colour_names, naming = output_colour_names(inputs)
    if naming:
        notes.append(naming)
    conversions = [(f"{k} to the working space", p.to_working) for k, p in inputs.items()]
    notes += [f"{what}: {note}" for what, c in conversions if isinstance(c, Conversion) and (note := matrix_note(c))]
    return InputsPlan(
        frames=frames,
        timeline=timeline,
        inputs=inputs,
        width=width,
        height=height,
        working=working,
        config=cfg,
        chain=chain,
        options=opts,
        notes=tuple(notes),
        origin=(x, y),
        colour_names=colour_names,
    )


def output_colour_names(inputs: Mapping[str, InputPlan]) -> tuple[tuple[str, ...], str | None]:
    """The output's colour channel names, and a note when the inputs' names do not give them.

    Three colour channels are R, G, B. One colour channel keeps the name that T0's and T1's
    channel share, without its layer (three one-channel ``G`` files give ``G``; ``depth.Z``
    gives ``Z``); W's name does not count, it holds weights. When T0 and T1 disagree, the
    channel is ``Y`` and the note says so.
    """
    if max(p.colour_channels for p in inputs.values()) == 3:
        return ("R", "G", "B"), None
    names = {label: _first_colour_name(inputs[label]) for label in ("T0", "T1")}
    if names["T0"] == names["T1"]:
        return (names["T0"],), None
    return ("Y",), f"T0's channel is {names['T0']!r} and T1's {names['T1']!r}: the output channel is named 'Y'"


def _first_colour_name(plan: InputPlan) -> str:
    selection = plan.selection[min(plan.selection)]
    return base_name(selection.names[0])


def _window_text(window: tuple[int, int, int, int]) -> str:
    x, y, w, h = window
    return f"{w}x{h}" + (f" at {x},{y}" if x or y else "")


def _input_files(inputs: Mapping[str, InputPlan]) -> list[str]:
    return [props.path for plan in inputs.values() for props in plan.props.values()]
