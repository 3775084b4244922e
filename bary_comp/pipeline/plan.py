"""Pre-flight: everything a render needs, checked from file headers before frame one.

A plan resolves every input (a base painting, paintings and weights: ``Inputs``), matches their frames, reads every header it will use (no
pixels), checks sizes, layers and colour spaces, and decides the output. Every problem found is
reported at once, so a bad frame 900 fails in the first second, not after 899 frames.
"""

from __future__ import annotations

import bisect
import os
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, fields

from bary_comp import filters
from bary_comp.colour.config import ColourConfig, load_config
from bary_comp.colour.convert import Conversion, conversion, matrix_note
from bary_comp.colour.spaces import SpaceChoice, choose_working_space, detect_input_space
from bary_comp.errors import BaryCompError, InputError, UsageError
from bary_comp.io.channels import Selection, base_name, select_channels
from bary_comp.io.probe import ImageProps, read_props
from bary_comp.io.sequence import Source, format_frames, parse_frames, resolve_source
from bary_comp.pipeline.input_plan import InputPlan
from bary_comp.pipeline.inputs import Inputs, InputSpec, Role, three_inputs
from bary_comp.pipeline.options import ChainLike, RenderOptions
from bary_comp.pipeline.output import OutputPlan, plan_output
from bary_comp.pipeline.plan_video import map_video_frames, number_videos
from bary_comp.recipe.record import with_recipe
from bary_comp.settings import BlendSpace, Missing, RampBasis, WeightPolicy, one_of

_MAX_LISTED = 12


@dataclass(frozen=True)
class InputsPlan:
    """The inputs part of a plan: frames, each input's files, channels and colour, the working
    space and the W chains. What the tools that render nothing to disk (preview, tune) need.

    ``chain`` is the first weight's chain (W's in the three-input form: the one the tools that
    try chains replace), ``other_chains`` those of the other weights, in the order of
    ``specs.weights``."""

    frames: tuple[int, ...]  # frames to render, in order
    timeline: tuple[int, ...]  # every frame of the sequence (temporal windows stop at its ends)
    inputs: Mapping[str, InputPlan]  # by label, in the order of specs
    width: int
    height: int
    working: SpaceChoice
    config: ColourConfig
    chain: filters.Chain
    options: RenderOptions
    specs: Inputs
    other_chains: tuple[filters.Chain, ...] = ()
    notes: tuple[str, ...] = field(default=())
    origin: tuple[int, int] = (0, 0)  # the display window's top-left pixel, shared by the inputs
    colour_names: tuple[str, ...] = ("R", "G", "B")  # the output's colour channels (see output_colour_names)

    @property
    def channels(self) -> int:
        return max(p.colour_channels for p in self.inputs.values())

    @property
    def has_alpha(self) -> bool:
        """Whether the base or any painting has alpha (a weight's alpha is no weight)."""
        return any(p.has_alpha for p in self.inputs.values() if p.role is not Role.weight)

    @property
    def weight_chains(self) -> tuple[filters.Chain, ...]:
        """Each weight's chain, in the order of ``specs.weights``."""
        return (self.chain, *self.other_chains)

    @property
    def chain_text(self) -> str:
        """The W chain as the summary and the output's metadata show it: the chain itself with
        one weight, ``W:key: hue=...; W:rim: blur=...`` (weights with a chain) with several."""
        if len(self.specs.weights) == 1:
            return str(self.chain)
        pairs = zip(self.specs.weights, self.weight_chains, strict=True)
        return "; ".join(f"{spec.label}: {chain}" for spec, chain in pairs if chain)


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


def as_chain(chain: ChainLike, *, option: str = "-w/--w-filter") -> filters.Chain:
    """A W chain given in any form (None, a filtergraph, a Chain, a sequence of filters) as a
    Chain; ``option`` names where it came from in an error."""
    if chain is None:
        return filters.Chain([])
    if isinstance(chain, str):
        try:
            return filters.parse(chain)
        except filters.FilterError as exc:
            raise UsageError(f"{option}: {exc}") from None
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


def _read_headers(
    paths: dict[int, str], max_pixels: int, problems: Problems, read: dict[str, tuple] | None = None
) -> dict[int, ImageProps]:
    """The headers of ``paths`` by frame; ``read`` holds what earlier inputs of the plan read, by
    path (the lights of one multilayer W share its files), so each file is read once."""
    found: dict[int, ImageProps] = {}
    read = {} if read is None else read

    def one(item):
        frame, path = item
        if path not in read:
            try:
                read[path] = (read_props(path, max_pixels=max_pixels), None)
            except BaryCompError as exc:
                read[path] = (None, exc)
        return (frame, *read[path])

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
    """Check everything a render of T0, T1 and W needs from headers alone; raise
    InputError/UsageError (exit 2)."""
    return make_plan_for(three_inputs(t0, t1, w, options), output, options)


def make_plan_for(inputs: Inputs, output: str, options: RenderOptions = RenderOptions()) -> Plan:
    """Check everything a render of ``inputs`` needs from headers alone; raise
    InputError/UsageError (exit 2)."""
    part = plan_for(inputs, options)
    input_paths = _input_files(part.inputs)
    directory_inputs = [os.path.realpath(s.path) for s in inputs if os.path.isdir(s.path)]
    out = plan_output(
        output,
        part.frames,
        part.width,
        part.height,
        part.inputs,
        part.working,
        part.config,
        part.options,
        input_paths,
        directory_inputs,
        origin=part.origin,
    )
    out = with_recipe(out, inputs, options)
    note = matrix_note(out.from_working) if isinstance(out.from_working, Conversion) else None
    notes = part.notes + ((f"the working space to the output: {note}",) if note else ())
    parts = {f.name: getattr(part, f.name) for f in fields(InputsPlan)}
    return Plan(**{**parts, "notes": notes}, output=out)


def plan_inputs(t0: str, t1: str, w: str, options: RenderOptions = RenderOptions()) -> InputsPlan:
    """The inputs part of the pre-flight for T0, T1 and W."""
    return plan_for(three_inputs(t0, t1, w, options), options)


def plan_for(specs: Inputs, options: RenderOptions = RenderOptions()) -> InputsPlan:
    """The inputs part of the pre-flight: every input resolved, mapped and its headers checked."""
    opts = options
    if opts.missing not in set(Missing):
        raise UsageError(f"--missing must be {one_of(Missing)}, got {opts.missing!r}")
    if opts.blend_space not in set(BlendSpace):
        raise UsageError(f"--blend-space must be {one_of(BlendSpace)}, got {opts.blend_space!r}")
    if opts.weights not in set(WeightPolicy):
        raise UsageError(f"--weights must be {one_of(WeightPolicy)}, got {opts.weights!r}")
    problems = Problems()
    _check_form(specs, problems)
    chains: list[filters.Chain] = []
    for spec in specs.weights:
        try:
            chains.append(as_chain(spec.chain, option=_chain_option(spec)))
        except UsageError as exc:
            problems.add(exc)
    requested = None
    if opts.frames is not None:
        requested = parse_frames(opts.frames) if isinstance(opts.frames, str) else tuple(sorted(set(opts.frames)))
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
    # A weight may need neighbours of the rendered frames for its chain's temporal filters.
    w_needed = {
        spec.label: _with_neighbours(frames, timeline, chain.radius_frames)
        for spec, chain in zip(specs.weights, chains, strict=True)
    }
    neighbours = {f for needed in w_needed.values() if needed is not frames for f in needed}

    cfg = load_config(opts.ocio)
    plans: dict[str, dict] = {}
    headers_read: dict[str, tuple] = {}
    for label, src in sources.items():
        weight = specs[label].role is Role.weight
        needed = w_needed[label] if weight else frames
        if not weight and neighbours and not src.is_still:
            # Filters before a temporal one run on W's neighbour frames too, and may read those
            # frames' T0/T1 as guides (regions, guided blur, flow_guide=t1): map the neighbour
            # frames the input has (a gap there is no error: a chain may never read it).
            have = set(src.frames)
            needed = tuple(sorted(set(frames) | {f for f in neighbours if f in have}))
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
            headers = _read_headers(paths, opts.max_pixels, problems, headers_read)
        plans[label] = {"source": src, "frame_map": frame_map, "props": headers}
    # Frames that are missing or unreadable are problems, but the frames read are checked too,
    # so that one pass lists every input's problems.

    # Sizes, channels and colour.
    sizes: dict[tuple[int, int, int, int], dict[str, None]] = {}  # window -> inputs' files (in order, once each)
    windows: dict[str, dict[tuple[int, int, int, int], str]] = {}  # label -> window -> its first file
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
            windows.setdefault(label, {}).setdefault(window, props.path)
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
    if len(sizes) > 1 and not specs.is_three:
        _size_problems(specs.base.label, windows, problems)
    elif len(sizes) > 1:
        described = "; ".join(
            f"{_window_text(window)}: {', '.join(list(names)[:2])}{' ...' if len(names) > 2 else ''}"
            for window, names in sizes.items()
        )
        problems.add(InputError(f"inputs differ in resolution (display window): {described}"))
    problems.raise_if_any()

    working = choose_working_space(spaces, cfg, opts.blend_space, opts.working_space, prefer=specs.paintings[0].label)
    for label, info in plans.items():
        inputs[label] = InputPlan(
            label=label,
            role=specs[label].role,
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

    for spec, chain in zip(specs.weights, chains, strict=True):
        for filt in chain:
            try:
                filt.preflight(width, height)
            except filters.FilterError as exc:
                problems.add(UsageError(f"{_chain_option(spec)}: {exc}"))
    problems.raise_if_any()
    notes = [
        f"{spec.label}'s alpha is ignored: its colour channels are the weights"
        for spec in specs.weights
        if inputs[spec.label].has_alpha
    ]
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
        chain=chains[0],
        options=opts,
        specs=specs,
        other_chains=tuple(chains[1:]),
        notes=tuple(notes),
        origin=(x, y),
        colour_names=colour_names,
    )


def output_colour_names(inputs: Mapping[str, InputPlan]) -> tuple[tuple[str, ...], str | None]:
    """The output's colour channel names, and a note when the inputs' names do not give them.

    Three colour channels are R, G, B. One colour channel keeps the name that the base's and
    the paintings' channels share, without its layer (three one-channel ``G`` files give ``G``;
    ``depth.Z`` gives ``Z``); the weights' names do not count, they hold weights. When the
    paintings disagree, the channel is ``Y`` and the note says so.
    """
    if max(p.colour_channels for p in inputs.values()) == 3:
        return ("R", "G", "B"), None
    names = {label: _first_colour_name(p) for label, p in inputs.items() if p.role is not Role.weight}
    if len(set(names.values())) == 1:
        return (next(iter(names.values())),), None
    (first, name), *rest = names.items()
    said = [f"{first}'s channel is {name!r}", *(f"{label}'s {n!r}" for label, n in rest)]
    return ("Y",), f"{', '.join(said[:-1])} and {said[-1]}: the output channel is named 'Y'"


def _check_form(specs: Inputs, problems: Problems) -> None:
    """The shape of the inputs: one weight per painting, or a ramp of two or more paintings
    with one knot each, strictly increasing; labels (the lights' names) used once."""
    labels = [spec.label for spec in specs]
    twice = sorted({label for label in labels if labels.count(label) > 1})
    if twice:
        problems.add(UsageError(f"inputs named twice: {', '.join(twice)} (give each light its own name)"))
    ramp = specs.ramp
    if ramp is None:
        if not specs.paintings or len(specs.paintings) != len(specs.weights):
            problems.add(
                UsageError(
                    f"{len(specs.paintings)} painting(s) and {len(specs.weights)} weight(s): "
                    "every light needs one painting and one weight"
                )
            )
        return
    count = 1 + len(specs.paintings)
    paths = ", ".join(spec.path for spec in (specs.base, *specs.paintings))
    if count < 2:
        problems.add(UsageError(f"a ramp needs two or more paintings, got {count} ({paths})"))
    if len(specs.weights) != 1:
        problems.add(UsageError(f"a ramp has one weight, got {len(specs.weights)}"))
    if len(ramp.knots) != count:
        problems.add(
            UsageError(f"--knots: {len(ramp.knots)} knot(s) for {count} paintings ({paths}): give one per painting")
        )
    elif any(not b > a for a, b in zip(ramp.knots, ramp.knots[1:])):
        problems.add(UsageError(f"--knots must increase strictly, got {','.join(f'{k:g}' for k in ramp.knots)}"))
    if ramp.basis not in set(RampBasis):
        problems.add(UsageError(f"--basis must be {one_of(RampBasis)}, got {ramp.basis!r}"))


def _chain_option(spec: InputSpec) -> str:
    """Where a weight's chain came from, for its errors: ``-w/--w-filter`` for W, else the label."""
    return "-w/--w-filter" if spec.label == "W" else f"{spec.label}'s W chain"


def _with_neighbours(frames: tuple[int, ...], timeline: tuple[int, ...], radius: int) -> tuple[int, ...]:
    """``frames`` and the frames within ``radius`` of them on the timeline (``frames`` itself
    when the radius is 0)."""
    if not radius:
        return frames
    index = {f: i for i, f in enumerate(timeline)}
    wanted: set[int] = set()
    for f in frames:
        i = index[f]
        wanted.update(timeline[max(0, i - radius) : i + radius + 1])
    return tuple(sorted(wanted))


def _size_problems(
    base: str, windows: Mapping[str, Mapping[tuple[int, int, int, int], str]], problems: Problems
) -> None:
    """One problem per input and display window that differs from the base's first frame's,
    naming the input's first file of that size."""
    expected, base_file = next(iter(windows.get(base, {}).items()), (None, ""))
    if expected is None:
        return  # the base's channels were refused: reported already
    for label, found in windows.items():
        for window, path in found.items():
            if window != expected:
                problems.add(
                    InputError(
                        f"{label}: {_window_text(window)} differs from {base}'s {_window_text(expected)} "
                        f"({base_file}) (display window)",
                        path=path,
                    )
                )


def _first_colour_name(plan: InputPlan) -> str:
    selection = plan.selection[min(plan.selection)]
    return base_name(selection.names[0])


def _window_text(window: tuple[int, int, int, int]) -> str:
    x, y, w, h = window
    return f"{w}x{h}" + (f" at {x},{y}" if x or y else "")


def _input_files(inputs: Mapping[str, InputPlan]) -> list[str]:
    return [props.path for plan in inputs.values() for props in plan.props.values()]
