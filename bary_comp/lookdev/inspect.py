"""``bary-comp inspect``: what the inputs are (T0, T1 and W; or a base and several lights; or the
paintings of a ramp and its weight) and what a render of them would do.

A render's pre-flight (:func:`bary_comp.pipeline.plan.make_plan_for`) stops at the first stage that has
problems, which is right for a render but leaves a user guessing why. Inspect describes every
input that resolves on its own (sequence, frames and gaps, headers, channels, colour space), then
runs the same pre-flight and lists its problems, so one command shows both what was found and
what is wrong. It reads headers only, never pixels.

Exit status: 0 when a render of these inputs would start, 2 when the pre-flight reports
problems (the report is printed in both cases).
"""

from __future__ import annotations

import contextlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

from bary_comp.colour.config import SRGB, load_config
from bary_comp.colour.spaces import SpaceChoice, detect_input_space, linear_counterpart
from bary_comp.errors import BaryCompError
from bary_comp.io.channels import Selection, layers_of, select_channels
from bary_comp.io.probe import ImageProps, read_props
from bary_comp.io.sequence import Source, format_frames, parse_frames, resolve_source
from bary_comp.io.video_probe import VideoProps
from bary_comp.pipeline.banded import chunk_rows, frames_through
from bary_comp.pipeline.inputs import Inputs, InputSpec, three_inputs
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.output import frame_rate
from bary_comp.pipeline.plan import make_plan_for, plan_for
from bary_comp.pipeline.plan_video import read_video_input, video_start


def view_plan(inputs: Inputs, options: RenderOptions, output: str | None = None):
    """The render's plan when an output is given, else the inputs part alone (nothing is written)."""
    return make_plan_for(inputs, output, options) if output is not None else plan_for(inputs, options)


def problem_lines(exc: BaryCompError) -> list[str]:
    """The single problems inside one pre-flight error (it joins several into one message)."""
    return [str(e) for e in getattr(exc, "problems", None) or [exc]]


@dataclass
class InputReport:
    """What was found for one input, JSON-able through :meth:`to_dict`."""

    label: str
    spec: str
    light: str | None = None  # the light a painting or weight belongs to
    knot: float | None = None  # a ramp's painting: the W value that gives it
    kind: str = "unresolved"  # "sequence", "still", "video" or "unresolved"
    pattern: str | None = None
    frames: tuple[int, ...] = ()
    gaps: tuple[int, ...] = ()
    headers_read: int = 0
    resolutions: list[tuple[tuple[int, int], tuple[int, ...]]] = field(default_factory=list)
    header: ImageProps | None = None  # of the first frame read
    layers: list[str] = field(default_factory=list)
    selection: Selection | None = None
    space: SpaceChoice | None = None
    errors: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        props = self.header
        out: dict[str, Any] = {
            "spec": self.spec,
            "kind": self.kind,
            "pattern": self.pattern,
            "frames": format_frames(self.frames) if self.frames else "",
            "frame_count": len(self.frames),
            "first_frame": self.frames[0] if self.frames else None,
            "last_frame": self.frames[-1] if self.frames else None,
            "gaps": format_frames(self.gaps) if self.gaps else "",
            "gap_count": len(self.gaps),
            "headers_read": self.headers_read,
            "resolutions": [
                {"width": s[0], "height": s[1], "frames": format_frames(f) if f != (0,) else ""}
                for s, f in self.resolutions
            ],
            "file": None,
            "errors": list(self.errors),
        }
        if self.light is not None:
            out["light"] = self.light
        if self.knot is not None:
            out["knot"] = self.knot
        if props is not None:
            out["file"] = {
                "path": props.path,
                "format": props.format_name,
                "width": props.width,
                "height": props.height,
                "bits_per_sample": props.bits_per_sample,
                "fps": props.fps,
                "metadata_colorspace": props.colorspace,
                "chromaticities": list(props.chromaticities) if props.chromaticities else None,
                "parts": [
                    {
                        "index": p.index,
                        "name": p.name,
                        "channels": list(p.channels),
                        "types": list(p.channel_types),
                        "deep": p.deep,
                        "data_window": list(p.data_window),
                        "display_window": list(p.display_window),
                        "tiles": list(p.tile_size) if p.tile_size else None,
                        "levels": p.levels if p.tile_size else None,
                        "line_order": p.line_order or None,
                    }
                    for p in props.parts
                ],
                "layers": list(self.layers),
            }
            if isinstance(props, VideoProps):
                out["file"]["video"] = {
                    "codec": props.codec,
                    "pixel_format": props.pixel_format,
                    "frame_count": props.frame_count,
                    "key_frames": len(props.key_frames),
                    "rate": props.rate_note,
                    "matrix": props.matrix,
                    "full_range": props.full_range,
                    "colour_tags": list(props.colour_notes),
                    "colour_problem": props.colour_problem,
                }
        if self.selection is not None:
            sel = self.selection
            out["selection"] = {
                "part": sel.part,
                "channels": list(sel.names),
                "colour_channels": len(sel.colour),
                "alpha": sel.alpha is not None,
            }
        else:
            out["selection"] = None
        out["colour_space"] = None if self.space is None else {"name": self.space.name, "reason": self.space.reason}
        return out


@dataclass
class Report:
    inputs: dict[str, InputReport]
    render: dict | None
    problems: list[str]
    stopped_early: bool = False  # the pre-flight stopped before its later checks

    @property
    def exit_code(self) -> int:
        return 2 if self.problems else 0

    def to_dict(self) -> dict:
        return {
            "ok": not self.problems,
            "inputs": {k: v.to_dict() for k, v in self.inputs.items()},
            "render": self.render,
            "problems": list(self.problems),
            "stopped_early": self.stopped_early,
        }


def _gaps(frames: tuple[int, ...]) -> tuple[int, ...]:
    if len(frames) < 2:
        return ()
    have = set(frames)
    return tuple(f for f in range(frames[0], frames[-1] + 1) if f not in have)


def _read_all(paths: dict[int, str], max_pixels: int):
    def one(item):
        frame, path = item
        try:
            return frame, read_props(path, max_pixels=max_pixels), None
        except BaryCompError as exc:
            if frame:
                exc.frame = frame
            return frame, None, str(exc)

    with ThreadPoolExecutor(max_workers=min(8, max(1, len(paths)))) as pool:
        return list(pool.map(one, sorted(paths.items())))


def describe_input(spec: InputSpec, options: RenderOptions, cfg, video_start: int = 1) -> InputReport:
    """Resolve one input and read its headers (those of the requested frames, else all); a
    video's frames are numbered from ``video_start``."""
    label = spec.label
    report = InputReport(label, spec.path, light=spec.light)
    try:
        src: Source = resolve_source(label, spec.path)
    except BaryCompError as exc:
        report.errors.append(str(exc))
        return report
    if src.is_still:
        report.kind, report.pattern = "still", src.still_path
        paths = {0: src.path(0)}
    elif src.is_video:
        return _describe_video(report, src, spec, options, cfg, video_start)
    else:
        report.kind, report.pattern = "sequence", str(src.pattern)
        report.frames = tuple(src.frames)
        report.gaps = _gaps(report.frames)
        wanted = report.frames
        if options.frames is not None:
            try:
                requested = parse_frames(options.frames) if isinstance(options.frames, str) else tuple(options.frames)
                wanted = tuple(f for f in report.frames if f in set(requested))
            except BaryCompError:
                pass  # reported by the pre-flight
        paths = {f: src.path(f) for f in wanted}
    results = _read_all(paths, options.max_pixels) if paths else []
    sizes: dict[tuple[int, int], list[int]] = {}
    for frame, props, error in results:
        if error is not None:
            report.errors.append(error)
            continue
        report.headers_read += 1
        sizes.setdefault((props.width, props.height), []).append(frame)
        if report.header is None:
            report.header = props
    report.resolutions = [(size, tuple(frames)) for size, frames in sizes.items()]
    props = report.header
    if props is None:
        return report
    report.layers = layers_of(props)
    try:
        report.selection = select_channels(props, spec.layer, label=label)
    except BaryCompError as exc:
        report.errors.append(str(exc))
    return _with_space(report, props, spec, cfg)


def _with_space(report: InputReport, props, spec: InputSpec, cfg) -> InputReport:
    """The report with the input's colour space (or the reason there is none) where a config is given."""
    if cfg is not None:
        try:
            report.space = detect_input_space(props, cfg, spec.colorspace, spec.colorspace_option)
        except BaryCompError as exc:
            report.errors.append(str(exc))
    return report


def _describe_video(
    report: InputReport, src: Source, spec: InputSpec, options: RenderOptions, cfg, start: int
) -> InputReport:
    report.kind, report.pattern = "video", src.video_path
    try:
        props = read_video_input(src, options)
    except BaryCompError as exc:
        report.errors.append(str(exc))
        return report
    report.header, report.headers_read = props, 1
    report.frames = tuple(range(start, start + props.frame_count))
    report.resolutions = [((props.width, props.height), (0,))]
    report.selection = select_channels(props, None, label=report.label)
    return _with_space(report, props, spec, cfg)


def _render_summary(plan, output_given: bool) -> dict:
    opts = plan.options
    weights = [_weight_summary(plan, spec, chain) for spec, chain in zip(plan.specs.weights, plan.weight_chains)]
    display = f"{opts.display} / {opts.view}" if opts.display else SRGB
    out = {
        "frames": format_frames(plan.frames),
        "frame_count": len(plan.frames),
        "timeline": format_frames(plan.timeline),
        "size": [plan.width, plan.height],
        "origin": list(plan.origin),
        "channels": plan.channels,
        "alpha": plan.has_alpha,
        "blend_space": opts.blend_space,
        "working_space": {"name": plan.working.name, "reason": plan.working.reason},
        "input_spaces": {
            k: {
                "name": v.space.name,
                "reason": v.space.reason,
                "matrix": [list(r) for r in v.to_working.matrix] if v.to_working.matrix else None,
            }
            for k, v in plan.inputs.items()
        },
        "w_chain": plan.chain_text,
        "w_chain_radius_frames": max(w["radius_frames"] for w in weights),
        "w_frames_read": weights[0]["frames_read"],
        "missing": opts.missing,
        "fps": frame_rate(plan.inputs, opts),
        "notes": list(plan.notes),
    }
    if not plan.specs.is_three:
        out["weights"] = weights
        ramp = plan.specs.ramp
        if ramp is None:
            out["weight_policy"] = str(opts.weights)
        else:
            out["ramp"] = {"knots": list(ramp.knots), "basis": str(ramp.basis)}
    if output_given:
        out["output"] = {
            "spec": plan.output.spec,
            "colour": plan.output.space,
            "linear": plan.output.linear,
            "existing": len(plan.output.existing),
        }
        out["frames_through"] = frames_through(plan.weight_chains, plan.height, plan.width, chunk_rows(plan.inputs))
    else:
        out["output"] = {
            "colour_linear_outputs": linear_counterpart(plan.working.name, plan.config),
            "colour_display_outputs": display,
        }
    return out


def _weight_summary(plan, spec: InputSpec, chain) -> dict:
    """One weight's chain and the frames of it the render reads."""
    read = sorted({sf for sf in plan.inputs[spec.label].frame_map.values() if sf is not None})
    return {
        "input": spec.label,
        "light": spec.light,
        "chain": str(chain),
        "radius_frames": chain.radius_frames,
        "frames_read": format_frames(read) if read else "(still)",
    }


def inspect_inputs(
    t0: str, t1: str, w: str, options: RenderOptions = RenderOptions(), output: str | None = None
) -> Report:
    """Describe T0, T1 and W, then run the render's pre-flight and collect its problems."""
    return inspect_for(three_inputs(t0, t1, w, options), options, output)


def inspect_for(specs: Inputs, options: RenderOptions = RenderOptions(), output: str | None = None) -> Report:
    """Describe every input, then run the render's pre-flight and collect its problems."""
    problems: list[str] = []
    cfg = None
    with contextlib.suppress(BaryCompError):  # the pre-flight reports it
        cfg = load_config(options.ocio)
    start = _video_start(specs, options)
    inputs = {spec.label: describe_input(spec, options, cfg, start) for spec in specs}
    if specs.ramp is not None:
        for spec, knot in zip((specs.base, *specs.paintings), specs.ramp.knots):
            inputs[spec.label].knot = knot
    render = None
    try:
        plan = view_plan(specs, options, output)
        render = _render_summary(plan, output is not None)
    except BaryCompError as exc:
        problems = problem_lines(exc)
    # Problems found here that the pre-flight never reached (it stops at its first failing stage).
    reached = "\n".join(problems)
    extra = [e for r in inputs.values() for e in r.errors if e not in reached]
    unresolved = any(r.kind == "unresolved" for r in inputs.values())
    stopped_early = bool(problems) and (bool(extra) or unresolved)
    return Report(inputs, render, problems + extra, stopped_early)


def _video_start(specs: Inputs, options: RenderOptions) -> int:
    """The videos' first frame number as the pre-flight sets it (from the inputs that resolve)."""
    sources = {}
    for spec in specs:
        with contextlib.suppress(BaryCompError):
            sources[spec.label] = resolve_source(spec.label, spec.path)
    return video_start(sources, options)


def _fmt_window(win) -> str:
    x, y, w, h = win
    return f"{w}x{h} at ({x},{y})"


def _fmt_storage(part) -> str:
    """Scanlines or tiles, levels and line order: ``tiles 64x64, mip-mapped (level 0 is read),
    line order increasingY``."""
    if part.tile_size:
        text = f"tiles {part.tile_size[0]}x{part.tile_size[1]}, {part.levels}"
        text += " (level 0 is read)" if part.levels != "one level" else ""
    else:
        text = "scanlines"
    return text + (f", line order {part.line_order}" if part.line_order else "")


def format_report(report: Report) -> str:
    """The human-readable report."""
    lines: list[str] = []
    for label, r in report.inputs.items():
        lines.append(f"{label}: {r.spec}")
        if r.light is not None:
            lines.append(f"  light    {r.light}")
        if r.knot is not None:
            lines.append(f"  knot     {r.knot:g} (the ramp's painting at W = {r.knot:g})")
        if r.kind == "unresolved":
            lines.append("  not resolved (see problems)")
            lines.append("")
            continue
        if r.kind == "still":
            lines.append(f"  still image {r.pattern} (held for every frame)")
        elif r.kind == "video":
            lines.append(f"  video    {r.pattern}")
            if r.frames:
                lines.append(
                    f"  frames   {format_frames(r.frames)} ({len(r.frames)} in the video, its first frame is "
                    f"frame {r.frames[0]})"
                )
        else:
            lines.append(f"  sequence {r.pattern}")
            count = len(r.frames)
            lines.append(f"  frames   {format_frames(r.frames) if r.frames else '(none on disk)'} ({count} on disk)")
            if r.gaps:
                lines.append(f"  gaps     {format_frames(r.gaps)} ({len(r.gaps)} missing inside the range)")
            else:
                lines.append("  gaps     none")
        props = r.header
        if props is not None:
            if len(r.resolutions) == 1:
                (w, h), _ = r.resolutions[0]
                lines.append(f"  size     {w}x{h} ({r.headers_read} header(s) read)")
            else:
                described = "; ".join(f"{w}x{h} (frames {format_frames(f)})" for (w, h), f in r.resolutions)
                lines.append(f"  size     differs: {described}")
            lines.append(f"  file     {props.path} ({props.format_name}, {props.bits_per_sample} bits per sample)")
            for part in props.parts:
                name = f" {part.name!r}" if part.name else ""
                types = sorted(set(part.channel_types))
                lines.append(
                    f"  part {part.index}{name}: channels {','.join(part.channels)} ({'/'.join(types)}); "
                    f"display window {_fmt_window(part.display_window)}, data window {_fmt_window(part.data_window)}"
                    + (" (deep)" if part.deep else "")
                )
                lines.append(f"    storage {_fmt_storage(part)}")
            if r.layers:
                lines.append(f"  layers   {', '.join(r.layers)}")
            if r.selection is not None:
                alpha = " + alpha" if r.selection.alpha is not None else ""
                lines.append(
                    f"  uses     {','.join(r.selection.names)} ({len(r.selection.colour)} colour channel(s){alpha})"
                )
            if isinstance(props, VideoProps):
                lines.append(
                    f"  stream   {props.codec}, {props.pixel_format}, {len(props.key_frames)} key frame(s), "
                    f"{props.rate_note}"
                )
                kind = (
                    "RGB"
                    if props.matrix == "rgb"
                    else "grey"
                    if props.parts[0].channels == ("Y",)
                    else props.matrix + " matrix"
                )
                lines.append(f"  decode   {kind}, {'full' if props.full_range else 'limited'} range")
                for note in props.colour_notes:
                    lines.append(f"  tag      {note}")
            if r.space is not None:
                lines.append(f"  colour   {r.space.name} ({r.space.reason})")
            lines.append(f"  fps      {props.fps:g}" if props.fps else "  fps      not in the file")
        lines.append("")
    if report.render is not None:
        rd = report.render
        lines.append("render")
        lines.append(f"  frames   {rd['frames']} ({rd['frame_count']})")
        origin = " at ({},{})".format(*rd["origin"]) if any(rd["origin"]) else ""
        lines.append(
            f"  size     {rd['size'][0]}x{rd['size'][1]}{origin}, {rd['channels']} colour channel(s)"
            + (" + alpha" if rd["alpha"] else "")
        )
        lines.append(
            f"  blend    {rd['blend_space']} in {rd['working_space']['name']} ({rd['working_space']['reason']})"
        )
        if "weights" in rd:
            if "ramp" in rd:
                knots = ",".join(f"{k:g}" for k in rd["ramp"]["knots"])
                lines.append(f"  ramp     knots {knots}, {rd['ramp']['basis']} basis")
            else:
                lines.append(f"  lights   {len(rd['weights'])}, weights {rd['weight_policy']}")
            for w in rd["weights"]:
                reads = f" (reads {w['input']} frames {w['frames_read']})" if w["radius_frames"] else ""
                lines.append(f"  {w['input']} chain  {w['chain'] or '(none)'}{reads}")
        else:
            chain = rd["w_chain"] or "(none)"
            reads = f" (reads W frames {rd['w_frames_read']})" if rd["w_chain_radius_frames"] else ""
            lines.append(f"  W chain  {chain}{reads}")
        out = rd["output"]
        if "spec" in out:
            lines.append(
                f"  output   {out['spec']} in {out['colour']}"
                + (f" ({out['existing']} existing)" if out["existing"] else "")
            )
            lines.append(f"  through  {rd['frames_through']}")
        else:
            lines.append(
                f"  output   EXR/HDR/float TIFF in {out['colour_linear_outputs']}; "
                f"PNG/JPEG/TIFF/DPX/video in {out['colour_display_outputs']}"
            )
        lines.append(f"  fps      {rd['fps']:g}")
        for note in rd["notes"]:
            lines.append(f"  note     {note}")
        lines.append("")
    if report.problems:
        lines.append(f"problems ({len(report.problems)}): a render would stop before frame one")
        lines.extend(f"  {p}" for p in report.problems)
        if report.stopped_early:
            lines.append("  (the pre-flight stops at its first failing stage; fix these and inspect again)")
    else:
        lines.append("no problems: a render would start")
    return "\n".join(lines) + "\n"


__all__ = ["inspect_inputs", "inspect_for", "format_report", "view_plan", "problem_lines", "Report", "InputReport"]
