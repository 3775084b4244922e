"""The render: read each input's frame, filter the weights, blend, encode, write; many frames at once.

Frames run on a thread pool (OpenImageIO, OpenCV and numpy release the GIL), with a bounded
number in flight so memory does not grow with the sequence. Results are consumed in frame
order: a video is encoded in order, image files are written by the workers themselves.
"""

from __future__ import annotations

import os
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Protocol

import numpy as np

from bary_comp.colour.config import SRGB
from bary_comp.colour.convert import conversion
from bary_comp.colour.file_primaries import METHOD
from bary_comp.colour.primaries import rgb_to_xyz
from bary_comp.errors import BaryCompError, Interrupted, RenderError
from bary_comp.filters.base import FrameContext
from bary_comp.io import tempfiles
from bary_comp.io.video_write import VideoWriter
from bary_comp.pipeline.banded import (
    BandedFrames,
    BandLayout,
    band_chains,
    chunk_rows,
    whole_frame_reason,
    whole_frames_forced,
    whole_weights,
)
from bary_comp.pipeline.blend import blend_weights, composite, composite_lights, composite_ramp, limit_weights
from bary_comp.pipeline.load import DecodedFrame, InputLoader, input_loaders
from bary_comp.pipeline.malloc import keep_freed_memory
from bary_comp.pipeline.output import carried_metadata
from bary_comp.pipeline.plan import InputsPlan, Plan
from bary_comp.pipeline.sinks import FrameSink, open_sink
from bary_comp.pipeline.wstage import LazyImages, WStage, guide_images
from bary_comp.recipe.record import video_tags
from bary_comp.settings import WeightPolicy

Progress = Callable[[int, int, int], None]  # (frames done, frames total, frame number)
_NO_GUIDES = LazyImages({})  # pointwise filters use no guide images


@dataclass
class RenderSummary:
    """What a render did, for the summary line and ``--json``."""

    output: str
    frames_rendered: int = 0
    frames_skipped: int = 0
    frames_total: int = 0
    seconds: float = 0.0
    working_space: str = ""
    input_spaces: dict = field(default_factory=dict)
    output_space: str = ""
    chain: str = ""
    nonfinite: dict = field(default_factory=dict)  # frame -> {input: count}
    notes: list = field(default_factory=list)

    @property
    def fps(self) -> float:
        return self.frames_rendered / self.seconds if self.seconds > 0 else 0.0

    def to_dict(self) -> dict:
        return {
            "output": self.output,
            "frames_rendered": self.frames_rendered,
            "frames_skipped": self.frames_skipped,
            "frames_total": self.frames_total,
            "seconds": round(self.seconds, 3),
            "fps": round(self.fps, 2),
            "working_space": self.working_space,
            "input_spaces": self.input_spaces,
            "output_space": self.output_space,
            "w_chain": self.chain,
            "nonfinite": {str(k): v for k, v in self.nonfinite.items()},
            "notes": self.notes,
        }

    def line(self) -> str:
        text = (
            f"bary-comp: rendered {self.frames_rendered} frame(s) to {self.output} in {self.seconds:.1f} s "
            f"({self.fps:.1f} frames/s); blend in {self.working_space}"
        )
        own = [label for label, space in self.input_spaces.items() if METHOD in space]
        if own:  # EXR primaries no OCIO space has: the matrix is in the notes (--json) and inspect
            text += f"; {', '.join(own)} in the file's own primaries ({METHOD})"
        if self.frames_skipped:
            text += f"; kept {self.frames_skipped} existing frame(s)"
        if self.nonfinite:
            frames = sorted(self.nonfinite)
            text += (
                f"; NaN/Inf replaced in {len(frames)} frame(s) (first: frame {frames[0]} {self.nonfinite[frames[0]]})"
            )
        return text


class FrameLoader(Protocol):
    """What the stages read an input through: an InputLoader, or the tuner's cache around one."""

    def load(self, frame: int) -> DecodedFrame: ...


@dataclass(frozen=True)
class _Result:
    frame: int
    planes: list | None
    nonfinite: dict


class FrameStages:
    """The stages of one frame from the inputs plan alone: load, W stage, blend. What previews
    and the tuner show, and what :class:`FrameRenderer` encodes and writes.

    ``stages(frame)`` returns the intermediate images; ``has_alpha`` is False where the output
    would drop alpha (the renderer decides), else the inputs'. Each weight has its own W stage
    (``wstages``, in the order of the plan's ``specs.weights``; ``wstage`` is the first).
    """

    def __init__(
        self, plan: InputsPlan, loaders: Mapping[str, FrameLoader] | None = None, *, has_alpha: bool | None = None
    ):
        self.plan = plan
        self.specs = plan.specs
        self.has_alpha = plan.has_alpha if has_alpha is None else has_alpha
        # Loaders may be shared by renderers of one plan with different chains (the tuner).
        self.loaders: Mapping[str, FrameLoader] = loaders or input_loaders(
            plan.inputs, plan.width, plan.height, alpha=self.has_alpha
        )
        chroma = plan.config.chromaticities(plan.working.name)
        self._rgb_to_xyz = rgb_to_xyz(chroma) if chroma else None
        self._blend_space = plan.options.blend_space
        self.wstages = [
            WStage(
                chain,
                plan.timeline,
                partial(self._load, spec.label),
                self._context,
                partial(self._guides, spec.label),
            )
            for spec, chain in zip(self.specs.weights, plan.weight_chains, strict=True)
        ]
        self.wstage = self.wstages[0]
        self.channels = plan.channels

    def _load(self, label: str, frame: int) -> np.ndarray:
        return self.loaders[label].load(frame).colour

    def _guides(self, weight: str, frame: int) -> LazyImages:
        """The guide images of a weight's chain on any frame, through the loaders."""
        return guide_images(
            partial(self._load, self.specs.base.label, frame),
            partial(self._load, self.specs.paintings[0].label, frame),
            partial(self._load, weight, frame),
        )

    def _context(self, frame, guides, neighbours, neighbour_guides=None):
        kwargs = dict(frame=frame, blend_space=self._blend_space, guides=guides, neighbours=neighbours)
        if neighbour_guides is not None:
            kwargs["neighbour_guides"] = neighbour_guides
        if self._rgb_to_xyz is not None:
            kwargs["rgb_to_xyz"] = self._rgb_to_xyz
        return FrameContext(**kwargs)

    def release_before(self, frame: int) -> None:
        """Forget every W stage's intermediate frames that no frame from ``frame`` on can need."""
        for wstage in self.wstages:
            wstage.release_before(frame)

    def stages(self, frame: int, *, keep_inputs: bool = True) -> dict[str, Any]:
        """Every stage of one frame in the working space: ``t0``, ``t1``, ``w`` (as read),
        ``w_filtered`` (after the chain and the clamp), ``composite``, ``alpha`` (or None) and
        ``nonfinite`` (NaN/Inf counts per input). ``composite`` and ``alpha`` are views of one
        array, ``result``, that holds both. With ``keep_inputs=False`` the composite may be
        written over T0's buffer (the render does not need T0 afterwards; a preview does).

        For any inputs (several lights, a ramp) ``t0`` is the base, ``t1``, ``w`` and
        ``w_filtered`` the first painting's and weight's, and ``paintings``, ``weights`` (as
        read) and ``weights_filtered`` (as blended: after the chain, the clamp and the weight
        policy) list every painting (the base not included) and weight in the order of the
        plan's ``specs``."""
        decoded = {spec.label: self.loaders[spec.label].load(frame) for spec in self.specs}
        layers = list(decoded.values())
        base, paintings, weights = self._split(layers)
        guides = [_decoded_guides(base, paintings[0], weight) for weight in weights]
        stages = self._blend(frame, layers, guides, keep_inputs=keep_inputs)
        counts = {label: d.nonfinite for label, d in decoded.items() if d.nonfinite}
        stages.update(t0=base.colour, t1=paintings[0].colour, w=weights[0].pixels, nonfinite=counts)
        stages.update(paintings=[p.colour for p in paintings], weights=[w.pixels for w in weights])
        return stages

    def _split(self, layers: Sequence) -> tuple[Any, list, list]:
        """Layers in the order of the specs as (base, paintings, weights)."""
        count = len(self.specs.paintings)
        return layers[0], list(layers[1 : 1 + count]), list(layers[1 + count :])

    def _blend(
        self, frame: int, layers: Sequence, guides: Sequence[Mapping] | None, *, keep_inputs: bool, filtered=None
    ) -> dict:
        """The blend of the layers (whole frames or bands, in the order of the specs) with the
        weights after their chains; ``guides`` per weight, None for bands (whose weights come
        ``filtered``). One painting and one weight: C = T1*W + T0*(1-W), as it always was;
        several lights: C = T0 + sum_i W_i (T1_i - T0) under the weight policy; a ramp:
        C = sum_k B_k(W) P_k. ``filtered``: each weight after its chain already (bands)."""
        base, paintings, weights = self._split(layers)
        has_alpha = self.has_alpha
        ramp = self.specs.ramp
        policy = WeightPolicy(self.plan.options.weights)
        # The policy is the lights' (with one light normalize and clamp are W's clamp: one
        # weight cannot sum past 1); a ramp's weight is clamped as W is.
        clamp = self.plan.options.clamp_w and (ramp is not None or policy is not WeightPolicy.free)
        blended = [
            self._weight(frame, wstage, chain, w, g, clamp=clamp, filtered=f)
            for wstage, chain, w, g, f in zip(
                self.wstages,
                self.plan.weight_chains,
                weights,
                guides or [_NO_GUIDES] * len(weights),
                filtered or [None] * len(weights),
                strict=True,
            )
        ]
        kept = [n for _, n in blended]  # each weight's own channels
        factors = [w for w, _ in blended]
        channels = max(self.channels, *kept)
        operand = self._operand(base, channels, has_alpha)
        reusable = not keep_inputs and (operand is not base.pixels or not base.shared)
        out = operand if reusable else None
        others = [self._operand(p, channels, has_alpha) for p in paintings]
        if self.specs.is_three:
            result = composite(operand, others[0], factors[0], out=out)
        elif ramp is not None:
            result = composite_ramp([operand, *others], factors[0], ramp.knots, ramp.basis, clamp=clamp, out=out)
        else:
            factors = limit_weights(factors, policy)
            result = composite_lights(operand, others, factors, out=out)
        # Without the alpha weight (the last channel of a weight of several channels).
        filtered = [w[:, :, : w.shape[2] - (has_alpha and w.shape[2] > 1)] for w in factors]
        return {
            "w_filtered": filtered[0],
            "weights_filtered": filtered,
            "composite": result[:, :, :channels],
            "alpha": result[:, :, channels:] if has_alpha else None,
            "result": result,
        }

    def _weight(
        self, frame: int, wstage: WStage, chain, w_decoded, guides, *, clamp: bool, filtered=None
    ) -> tuple[np.ndarray, int]:
        """One weight as blended (after its chain and the clamp, with the alpha weight when
        alpha is blended) and its own channel count; ``filtered``: after its chain already."""
        has_alpha = self.has_alpha
        if chain:
            w = wstage(frame, guides, w=w_decoded.pixels) if filtered is None else filtered
            if w.dtype != np.float32:
                raise RenderError(f"the W chain returned {w.dtype}, not float32")
            return blend_weights(w, clamp=clamp, alpha_weight=has_alpha), w.shape[2]
        # W as loaded holds no NaN/Inf, and W decoded from integer codes lies in [0, 1].
        w = w_decoded.pixels
        weights = blend_weights(w, clamp=clamp, alpha_weight=has_alpha, finite=True, bounded=w_decoded.bounded)
        return weights, w.shape[2]

    @staticmethod
    def _operand(layer, channels: int, has_alpha: bool) -> np.ndarray:
        """T0 or T1 as ``channels`` colour channels (+ alpha, 1 where the input has none)."""
        pixels = layer.pixels
        if pixels.shape[2] == channels + has_alpha and layer.channels == channels:
            return pixels
        out = np.empty(pixels.shape[:2] + (channels + has_alpha,), np.float32)
        out[:, :, :channels] = layer.colour
        if has_alpha:
            out[:, :, channels:] = 1.0 if layer.alpha is None else layer.alpha
        return out

    def to_display(self, array: np.ndarray) -> np.ndarray:
        """A working-space image as the display outputs show it (float32, [0, 1] not enforced)."""
        return conversion(self.plan.config, self.plan.working.name, SRGB)(array)


def _decoded_guides(base: DecodedFrame, painting: DecodedFrame, weight: DecodedFrame) -> LazyImages:
    """The guides of a weight's chain from decoded frames: the base, the first painting, the weight."""
    return guide_images(lambda: base.colour, lambda: painting.colour, lambda: weight.pixels)


class FrameRenderer(FrameStages):
    """Everything needed to render one frame of a plan; shared by the worker threads.

    ``renderer(frame)`` renders and writes a frame, encoded as the output plan says: in bands
    of rows (``bary_comp.pipeline.banded``) unless a W filter needs the whole frame.
    ``renderer.render(frames)`` renders several, band by band together (temporal chains).
    """

    plan: Plan
    loaders: Mapping[str, InputLoader]  # read by bands, which needs the loader itself

    def __init__(self, plan: Plan, loaders: dict[str, InputLoader] | None = None):
        out = plan.output
        # Alpha is read and blended only when the output stores it (not for 4:2:0 video).
        super().__init__(
            plan, loaders, has_alpha=out.codec.keeps_alpha(plan.has_alpha) if out.codec else plan.has_alpha
        )
        self._names = plan.colour_names
        if plan.has_alpha and not out.is_video:
            self._names += ("A",)
        self._metadata = out.metadata + (("bary-comp:w_chain", plan.chain_text),)
        # The format the video writer encodes (it takes it from the same codec and alpha).
        self.pix_fmt = out.codec.pixel_format(plan.has_alpha) if out.codec else None
        chains = plan.weight_chains
        self.whole_frame_reason = whole_frame_reason(chains, plan.height, plan.width)
        # A chain that needs the whole frame makes its weight whole, nothing else: T0, T1, the
        # other weights and the blend still go in bands.
        self._whole_forced = whole_frames_forced()
        whole = whole_weights(chains, plan.height, plan.width)
        self.whole_labels = frozenset(self.specs.weights[k].label for k in whole)
        banded_chains = band_chains(chains, plan.height, plan.width)
        self.layout = BandLayout.of(banded_chains, plan.height, plan.width, chunk_rows(plan.inputs))
        self.bands = BandedFrames(
            self.specs,
            banded_chains,
            plan.timeline,
            (plan.width, plan.height),
            self.layout,
            self.loaders,
            make_context=self._context,
            blend=self._blend,
            open_sink=self._sink,
            whole=self.whole_labels,
            whole_weight=self._whole_weight,
        )

    def _whole_weight(self, frame: int, label: str) -> tuple[np.ndarray, int]:
        """A weight after its chain on the whole frame (the whole-frame W stage, guides read
        whole when a filter asks) and the NaN/Inf its decoding replaced."""
        k = [spec.label for spec in self.specs.weights].index(label)
        decoded = self.loaders[label].load(frame)
        w = self.wstages[k](frame, self._guides(label, frame), w=decoded.pixels)
        if w.dtype != np.float32:
            raise RenderError(f"the W chain returned {w.dtype}, not float32")
        return w, decoded.nonfinite

    def streams_in_bands(self) -> bool:
        """Frames go through in bands of rows, never whole, unless a W filter needs the whole
        frame (then its weight alone is made whole, :attr:`whole_labels`) or
        ``BARY_COMP_WHOLE_FRAMES`` asks for whole frames."""
        return self.whole_frame_reason is None

    def _all_whole(self) -> bool:
        """Every input whole: the reference ``BARY_COMP_WHOLE_FRAMES`` asks for."""
        return self._whole_forced

    def _frame_metadata(self, frame: int) -> tuple:
        t1 = self.plan.inputs[self.specs.paintings[0].label]
        source = t1.source_frame(frame)
        t1_props = t1.props[source] if source is not None else None
        return (carried_metadata(t1_props) if t1_props else ()) + self._metadata

    def _sink(self, frame: int) -> FrameSink:
        return open_sink(
            self.plan.output,
            frame,
            self.plan.width,
            self.plan.height,
            names=self._names,
            metadata=() if self.plan.output.is_video else self._frame_metadata(frame),
            pix_fmt=self.pix_fmt,
            has_alpha=self.has_alpha,
        )

    def units(self, frames: list[int], workers: int) -> list[tuple[int, ...]]:
        """The frames as the units of work handed to the workers (see :meth:`render`)."""
        if self._all_whole():
            return [(f,) for f in frames]
        return self.layout.groups(frames, workers, video=self.plan.output.is_video)

    def render(self, frames: tuple[int, ...]) -> list[_Result]:
        """Render and write ``frames`` (band by band together, the weights whose chains need
        the whole frame made whole first)."""
        if self._all_whole():
            return [self._render_whole(f) for f in frames]
        return [_Result(*r) for r in self.bands.render(frames)]

    def _render_whole(self, frame: int) -> _Result:
        stages = self.stages(frame, keep_inputs=False)
        counts = stages["nonfinite"]
        band = {key: stages[key] for key in ("composite", "alpha", "result")}
        del stages  # the inputs' buffers go before the (slow) write of the file, not after it
        sink = self._sink(frame)
        try:
            sink.write(0, band)
            planes = sink.close()
        except BaseException:
            sink.abort()
            raise
        return _Result(frame, planes, counts)

    def __call__(self, frame: int) -> _Result:
        return self.render((frame,))[0]


def new_summary(plan: Plan) -> tuple[RenderSummary, list[int]]:
    """The summary of a run about to start and the frames it must render; creates the output
    folder and removes what a killed run left there."""
    out = plan.output
    summary = RenderSummary(
        output=out.spec,
        frames_total=len(plan.frames),
        working_space=str(plan.working),
        input_spaces={k: str(v.space) for k, v in plan.inputs.items()},
        output_space=out.space,
        chain=plan.chain_text,
        notes=list(plan.notes),
    )
    frames = list(plan.frames)
    if plan.options.skip_existing and not out.is_video:
        existing = set(out.existing)
        frames = [f for f in frames if out.path(f) not in existing]
        summary.frames_skipped = len(plan.frames) - len(frames)
    folder = os.path.dirname(os.path.abspath(out.path(plan.frames[0])))
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as exc:
        raise RenderError(f"cannot create the output folder ({exc.strerror})", path=folder) from None
    stale = tempfiles.remove_stale(folder)
    if stale:
        summary.notes.append(f"removed {len(stale)} unfinished file(s) of an interrupted run")
    return summary, frames


def open_video(plan: Plan):
    """The video writer of a plan whose output is a video."""
    out = plan.output
    assert out.codec is not None, "a video output has a codec"
    return VideoWriter(
        out.spec,
        width=plan.width,
        height=plan.height,
        fps=out.fps,
        codec=out.codec,
        crf=plan.options.crf,
        preset=plan.options.encoder_preset,
        has_alpha=plan.has_alpha,
        transfer=out.transfer,
        metadata={"comment": f"bary-comp {plan.chain_text}".strip(), **video_tags(out)},
        threads=plan.options.encoder_threads,
        lookahead_frames=plan.options.encoder_lookahead_frames,
    )


def run_plan(plan: Plan, *, progress: Progress | None = None, cancel: threading.Event | None = None) -> RenderSummary:
    """Render a plan on this machine."""
    out = plan.output
    summary, frames = new_summary(plan)
    keep_freed_memory()
    renderer = FrameRenderer(plan)
    start = time.perf_counter()
    writer = None
    try:
        if out.is_video:
            writer = open_video(plan)
        _run_frames(renderer, frames, _workers(plan, renderer), writer, summary, progress, cancel)
        if writer is not None:
            writer.close()
            writer = None
    except BaseException:
        if writer is not None:
            writer.discard()
        tempfiles.remove_all()
        raise
    finally:
        summary.seconds = time.perf_counter() - start
    return summary


def _workers(plan: Plan, renderer: FrameRenderer) -> int:
    """``--jobs``, else one worker per core, and one more when image files stream through in
    bands: their workers spend part of each frame in Python between library calls, and the
    extra worker keeps the cores busy then (measured: 7-10% less wall time at 1080p, for a few
    bands more memory). Not with a halo or a temporal filter, whose bands hold more rows (or
    frames) and spend their time in the filters. A video's frames already overlap with the
    encoder's own threads."""
    if plan.options.jobs > 0:
        return plan.options.jobs
    cores = plan.options.workers
    pointwise = renderer.layout.halo == 0 and renderer.layout.radius == 0
    return cores + 1 if renderer.streams_in_bands() and pointwise and not plan.output.is_video else cores


def _run_frames(
    renderer: FrameRenderer,
    frames: list[int],
    workers: int,
    writer,
    summary: RenderSummary,
    progress: Progress | None,
    cancel: threading.Event | None,
) -> None:
    total = len(frames)
    pending: deque = deque()
    todo = iter(renderer.units(frames, workers))
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="bary-comp")

    def submit_next() -> None:
        unit = next(todo, None)
        if unit is not None:
            pending.append((unit, pool.submit(renderer.render, unit)))

    try:
        # Frames are queued ahead of the one awaited, so that a worker whose frame finished
        # early starts the next one instead of waiting for its neighbour. Image files are written
        # by the workers, so a queued or finished frame holds no pixels; a video is encoded
        # here, and a finished frame holds its planes until its turn.
        for _ in range(2 * workers if writer is None else workers + 2):
            submit_next()
        while pending:
            unit, future = pending.popleft()
            try:
                results = future.result()
            except BaryCompError as exc:
                if exc.frame is None:
                    exc.frame = unit[0]
                raise
            except MemoryError:
                raise RenderError("out of memory; lower --jobs", frame=unit[0]) from None
            except Exception as exc:  # noqa: BLE001 - reported as one line naming the frame
                raise RenderError(f"unexpected failure: {type(exc).__name__}: {exc}", frame=unit[0]) from exc
            for result in results:
                frame = result.frame
                if writer is not None:
                    writer.write_planes(result.planes)
                if result.nonfinite:
                    summary.nonfinite[frame] = result.nonfinite
                summary.frames_rendered += 1
                if progress is not None:
                    progress(summary.frames_rendered, total, frame)
            if cancel is not None and cancel.is_set():
                raise Interrupted(
                    f"stopped after {summary.frames_rendered} of {total} frames (last complete: frame {frame})",
                    signum=int(getattr(cancel, "signum", 2)),
                )
            renderer.release_before(pending[0][0][0] if pending else frame)
            submit_next()
    finally:
        for _, future in pending:
            future.cancel()
        pool.shutdown(wait=True, cancel_futures=True)
